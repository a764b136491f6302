#include "base/file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

namespace gradeflow {

namespace {

std::string Lower(std::string m) {  // "No such file or directory" -> "no such file or directory"
  if (!m.empty()) m[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(m[0])));
  return m;
}

}  // namespace

bool ReadTextFile(const std::string& path, std::string* out, std::string* why) {
  auto fail = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return false;
  };
  auto sys = [&](int e) { return fail(Lower(std::strerror(e))); };
  // O_NONBLOCK: opening a FIFO does not wait for a writer; what is not a regular file is refused
  // before anything is read from it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return errno == EISDIR ? fail("is a directory") : sys(errno);
  struct stat sb {};
  if (::fstat(fd, &sb) != 0) {
    const int e = errno;
    ::close(fd);
    return sys(e);
  }
  if (!S_ISREG(sb.st_mode)) {
    ::close(fd);
    if (S_ISDIR(sb.st_mode)) return fail("is a directory");
    if (S_ISFIFO(sb.st_mode)) return fail("is a FIFO (named pipe), not a file");
    return fail("is not a regular file");
  }
  out->clear();
  out->reserve(static_cast<std::size_t>(sb.st_size));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return sys(e);
    }
    if (n == 0) break;
    out->append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return true;
}

bool WriteFileAtomically(const std::string& path, std::string_view bytes, std::string* why) {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(tmp + ": cannot write: " + Lower(std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return fail(tmp + ": cannot write: " + Lower(std::strerror(e)));
    }
    done += static_cast<std::size_t>(n);
  }
  // The bytes are on the disk before the name points at them: a crash leaves the old file or
  // the new one, never a part.
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(tmp + ": cannot write: " + Lower(std::strerror(e)));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail(tmp + ": cannot write: " + Lower(std::strerror(e)));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return fail(path + ": cannot replace: " + Lower(std::strerror(e)));
  }
  return true;
}

}  // namespace gradeflow
