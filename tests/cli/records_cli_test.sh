#!/usr/bin/env bash
# End-to-end test of `gradeflow users|audit|approve` (docs/records.md): users and roles, API
# keys printed once, approvals signed by password (refused for operators and wrong passwords),
# the audit trail verified, exported as RFC 4180 CSV (formula-like cells neutralized) and JSON,
# and tampering (through Python's sqlite3 module, as anyone with file access could) detected.
# Usage: records_cli_test.sh path/to/gradeflow SOURCE_DIR
set -u
GF=${1:?usage: records_cli_test.sh GRADEFLOW SOURCE_DIR}
SRC=${2:?usage: records_cli_test.sh GRADEFLOW SOURCE_DIR}
command -v python3 >/dev/null || { echo "python3 is needed"; exit 77; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() {  # check DESCRIPTION COMMAND...: the command must succeed
  local what=$1; shift
  if ! "$@" >"$T/out" 2>"$T/err" </dev/null; then
    echo "FAIL: $what"; cat "$T/out" "$T/err"; fail=1
  fi
}
refuse() {  # refuse DESCRIPTION CODE EXPECTED-TEXT COMMAND...: exit CODE, saying TEXT on stderr
  local what=$1 code=$2 text=$3; shift 3
  "$@" >"$T/out" 2>"$T/err" </dev/null
  local rc=$?
  if [ "$rc" != "$code" ]; then
    echo "FAIL: $what (exit $rc, expected $code)"; cat "$T/out" "$T/err"; fail=1
  elif ! grep -qF -- "$text" "$T/err"; then
    echo "FAIL: $what: expected '$text' in:"; cat "$T/err"; fail=1
  fi
}
expect() {  # expect DESCRIPTION TEXT FILE: the file must contain TEXT
  grep -qF -- "$2" "$3" || { echo "FAIL: $1: expected '$2' in:"; cat "$3"; fail=1; }
}

DB=$T/records.db
printf 'engineer pass\n' >"$T/eng.pw"
printf 'operator pass\n' >"$T/op.pw"
printf 'short\n' >"$T/short.pw"
printf 'viewer pass\n' >"$T/open.pw"
chmod 644 "$T/open.pw"

# 1. Users: the first command creates the database and its key (0600). A password file that
# others can read is refused (as the key file is), before anything is created.
umask 022
refuse "password file readable by others" 2 "password file $T/open.pw is accessible by group or others (mode 0644)" \
  "$GF" users add eng --role engineer --store "$DB" --password-file "$T/open.pw"
[ ! -e "$DB" ] || { echo "FAIL: a refused users add created the database"; fail=1; }
chmod 600 "$T/eng.pw" "$T/op.pw" "$T/short.pw"
check "add engineer" "$GF" users add eng --role engineer --store "$DB" --password-file "$T/eng.pw"
expect "key created" "created database" "$T/err"
[ "$(stat -c %a "$DB.key")" = 600 ] || { echo "FAIL: key mode $(stat -c %a "$DB.key")"; fail=1; }
for f in "$DB" "$DB-wal" "$DB-shm"; do
  if [ -e "$f" ] && [ "$(stat -c %a "$f")" != 600 ]; then echo "FAIL: $f mode $(stat -c %a "$f")"; fail=1; fi
done
[ "$(stat -c %a "$DB")" = 600 ] || { echo "FAIL: database mode $(stat -c %a "$DB")"; fail=1; }
[ "$(stat -c %s "$DB.key")" = 32 ] || { echo "FAIL: key size"; fail=1; }
check "add operator" "$GF" users add op --role operator --store "$DB" --password-file "$T/op.pw"
refuse "password on the command line" 2 "" \
  "$GF" users add x --role viewer --store "$DB" --password secret123
refuse "no password without a terminal" 2 "no password" \
  "$GF" users add x --role viewer --store "$DB"
refuse "short password" 1 "too short" \
  "$GF" users add x --role viewer --store "$DB" --password-file "$T/short.pw"
refuse "bad name" 1 "invalid user name" \
  "$GF" users add "Bad Name" --role viewer --store "$DB" --password-file "$T/op.pw"
refuse "bad role" 2 "unknown role" \
  "$GF" users add y --role root --store "$DB" --password-file "$T/op.pw"
refuse "existing user" 1 "already exists" \
  "$GF" users add op --role viewer --store "$DB" --password-file "$T/op.pw"
check "list" "$GF" users list --store "$DB"
expect "list names eng" "eng                  engineer" "$T/out"
check "role" "$GF" users role op --role viewer --store "$DB"
expect "role change" "op: operator -> viewer" "$T/out"
check "disable" "$GF" users disable op --store "$DB"
check "list json" "$GF" users list --store "$DB" --json
python3 - "$T/out" <<'EOF' || { echo "FAIL: users list --json"; fail=1; }
import json, sys
u = {x["name"]: x for x in json.load(open(sys.argv[1]))}
assert u["op"]["role"] == "viewer" and u["op"]["disabled"] is True, u
assert u["eng"]["role"] == "engineer" and u["eng"]["disabled"] is False, u
EOF
check "enable" "$GF" users enable op --store "$DB"
refuse "passwd: password file readable by others" 2 "is accessible by group or others" \
  "$GF" users passwd op --store "$DB" --password-file "$T/open.pw"
check "passwd" "$GF" users passwd op --store "$DB" --password-file "$T/op.pw"
refuse "list of a missing database" 3 "no database" "$GF" users list --store "$T/none.db"
[ ! -e "$T/none.db" ] || { echo "FAIL: a missing database was created"; fail=1; }

# Password files and charts that are not files: refused at once (a FIFO is not opened).
mkdir -p "$T/adir"
mkfifo "$T/afifo"
refuse "password file: a directory" 2 "cannot read password file $T/adir: is a directory" \
  timeout 20 "$GF" users add x --role viewer --store "$DB" --password-file "$T/adir"
refuse "password file: a FIFO" 2 "cannot read password file $T/afifo: is a FIFO" \
  timeout 20 "$GF" users add x --role viewer --store "$DB" --password-file "$T/afifo"
refuse "approve: a FIFO as the chart" 1 "cannot read chart $T/afifo: is a FIFO" \
  timeout 20 "$GF" approve --store "$DB" --user eng --password-file "$T/eng.pw" "$T/afifo"

# 2. API keys: the full key alone on stdout, once.
check "key add" "$GF" users key add --name historian --role operator --store "$DB"
KEY=$(cat "$T/out")
[[ "$KEY" =~ ^k_[0-9a-f]{16}\.[0-9a-f]{64}$ ]] || { echo "FAIL: key output '$KEY'"; fail=1; }
[ "$(wc -l <"$T/out")" = 1 ] || { echo "FAIL: key add printed more than the key"; fail=1; }
ID=${KEY%%.*}
check "key list" "$GF" users key list --store "$DB"
expect "key listed" "$ID" "$T/out"
grep -qF "${KEY#*.}" "$T/out" && { echo "FAIL: key list shows the secret"; fail=1; }
check "key revoke" "$GF" users key revoke "$ID" --store "$DB"
check "key list" "$GF" users key list --store "$DB"
expect "key revoked" "revoked" "$T/out"
refuse "revoke a missing key" 1 "no API key" "$GF" users key revoke k_nope --store "$DB"

# 3. Approvals signed with the password.
cp "$SRC/library/quadtank/A-B.xml" "$T/A-B.xml"
check "approve" "$GF" approve --store "$DB" --user eng --password-file "$T/eng.pw" \
  --meaning "approved for operation" "$T/A-B.xml"
expect "approved" "approved A-B" "$T/out"
refuse "wrong password" 1 "wrong password" \
  "$GF" approve --store "$DB" --user eng --password-file "$T/op.pw" "$T/A-B.xml"
refuse "operator may not approve" 1 "needs engineer or admin" \
  "$GF" approve --store "$DB" --user op --password-file "$T/op.pw" "$T/A-B.xml"
printf 'not a chart' >"$T/bad.xml"
refuse "invalid chart" 1 "is not a valid chart" \
  "$GF" approve --store "$DB" --user eng --password-file "$T/eng.pw" "$T/bad.xml"
check "approve a library" "$GF" approve --store "$DB" --user eng --password-file "$T/eng.pw" \
  --library "$SRC/library/quadtank"
[ "$(grep -c '^approved ' "$T/out")" = 6 ] || { echo "FAIL: library approval"; cat "$T/out"; fail=1; }
echo "<!-- changed -->" >>"$T/A-B.xml"
check "list approvals" "$GF" approve --list --store "$DB" --json
python3 - "$T/out" "$T/A-B.xml" "$SRC/library/quadtank/A-B.xml" <<'EOF' || { echo "FAIL: approvals by hash"; fail=1; }
import hashlib, json, sys
approvals = json.load(open(sys.argv[1]))
in_force = {a["hash"] for a in approvals if not a["revoked"]}
changed = hashlib.sha256(open(sys.argv[2], "rb").read()).hexdigest()
original = hashlib.sha256(open(sys.argv[3], "rb").read()).hexdigest()
assert original in in_force, "the original chart is approved"
assert changed not in in_force, "a changed file is not approved"
assert len(approvals) == 7 and all(a["user"] == "eng" for a in approvals), approvals
EOF
check "revoke" "$GF" approve --revoke --store "$DB" --user eng --password-file "$T/eng.pw" \
  "$SRC/library/quadtank/A-B.xml"
check "list approvals" "$GF" approve --list --store "$DB"
[ "$(grep -c 'in force' "$T/out")" = 5 ] || { echo "FAIL: revoke"; cat "$T/out"; fail=1; }

# 4. The audit trail: intact, exported, then tampered with.
check "verify" "$GF" audit verify --store "$DB"
expect "intact" "chain intact" "$T/out"
check "export csv" "$GF" audit export --store "$DB" -o "$T/audit.csv"
check "export json" "$GF" audit export --store "$DB" --format json
cp "$T/out" "$T/audit.json"
check "export since" "$GF" audit export --store "$DB" --since 2000-01-01T00:00:00Z --until 4102444800
python3 - "$T/audit.csv" "$T/audit.json" "$T/out" <<'EOF' || { echo "FAIL: export"; fail=1; }
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
header, rows = rows[0], rows[1:]
assert header[:3] == ["seq", "time", "unix_time"] and header[-1] == "mac", header
entries = json.load(open(sys.argv[2]))
assert len(rows) == len(entries) > 10, (len(rows), len(entries))
for r, e in zip(rows, entries):
    assert int(r[0]) == e["seq"] and r[6] == e["action"] and json.loads(r[8]) == e["what"], (r, e)
actions = [(e["action"], e["user"], e["result"]) for e in entries]
assert ("approve", "eng", "accepted") in actions, actions
assert ("approve", "eng", "refused") in actions, "wrong password is audited"
assert ("approve", "op", "refused") in actions, "operator refusal is audited"
assert any(a == "key.add" for a, _, _ in actions) and any(a == "user.role" for a, _, _ in actions)
assert all(e["client"] == "cli" for e in entries)
assert len(list(csv.reader(open(sys.argv[3], newline="")))) == len(rows) + 1
EOF
refuse "bad --since" 2 "not a time" "$GF" audit export --store "$DB" --since yesterday

# Cells a spreadsheet would evaluate (=, +, -, @, tab, CR first) are exported as text in CSV
# (a single quote before them); the JSON export keeps them exactly.
INJ=$T/inj.db
check "inj user" "$GF" users add eng --role engineer --store "$INJ" --password-file "$T/eng.pw"
for reason in '=HYPERLINK("http://example.com/x","y")' '+1+2' '-2+3' '@SUM(A1:A2)' \
    "$(printf '\tTAB')" "$(printf '\rCR')" 'plain, text'; do
  refuse "refused approval with a reason" 1 "wrong password" "$GF" approve --store "$INJ" \
    --user eng --password-file "$T/op.pw" --reason "$reason" "$T/A-B.xml"
done
check "inj csv" "$GF" audit export --store "$INJ" -o "$T/inj.csv"
check "inj json" "$GF" audit export --store "$INJ" --format json -o "$T/inj.json"
python3 - "$T/inj.csv" "$T/inj.json" <<'EOF' || { echo "FAIL: CSV formula injection"; fail=1; }
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
header, rows = rows[0], rows[1:]
entries = json.load(open(sys.argv[2]))
col = {name: i for i, name in enumerate(header)}
reasons = [e["reason"] for e in entries if e["action"] == "approve"]
assert reasons == ['=HYPERLINK("http://example.com/x","y")', "+1+2", "-2+3", "@SUM(A1:A2)",
                   "\tTAB", "\rCR", "plain, text"], reasons
for r, e in zip(rows, entries):
    cell = r[col["reason"]]
    if e["reason"][:1] in ("=", "+", "-", "@", "\t", "\r"):
        assert cell == "'" + e["reason"], (cell, e["reason"])
    else:
        assert cell == e["reason"], (cell, e["reason"])
    assert r[col["seq"]] == str(e["seq"]) and r[col["status"]] == str(e["status"]), r
    assert float(r[col["unix_time"]]) == round(e["unix_time"], 6), r
    for c in r:
        assert c[:1] not in ("=", "+", "-", "@", "\t", "\r"), ("a formula-like cell", c, r)
EOF

# A second database's key is the wrong key for this one.
check "other db" "$GF" users key add --name x --role viewer --store "$T/other.db"
refuse "wrong key" 1 "wrong key" "$GF" audit verify --store "$DB" --key "$T/other.db.key"
# The server does not start on records that would not be written or not be its own.
refuse "serve with another store's key" 1 \
  "wrong key: the audit key file $T/other.db.key is not the key of database $DB" \
  "$GF" serve --plant quadtank --store "$DB" --audit-key "$T/other.db.key" --port 0
cp "$T/other.db.key" "$T/gone.db.key"
refuse "serve on a deleted store beside its key" 1 \
  "database $T/gone.db does not exist, but its audit key file $T/gone.db.key does" \
  "$GF" serve --plant quadtank --store "$T/gone.db" --port 0
: >"$T/gone.db"
refuse "an emptied store beside its key" 3 "database $T/gone.db is empty, but its audit key file" \
  "$GF" users list --store "$T/gone.db"
check "--init: a new store bound to the key" \
  "$GF" users add fresh --role viewer --store "$T/gone.db" --password-file "$T/op.pw" --init
check "the new store verifies" "$GF" audit verify --store "$T/gone.db"
chmod 644 "$DB.key"
refuse "key readable by others" 3 "accessible by group or others" "$GF" audit verify --store "$DB"
chmod 600 "$DB.key"
python3 - "$DB" <<'EOF'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("DROP TRIGGER audit_no_update")
db.execute("UPDATE audit SET reason = 'nothing happened' WHERE seq = 3")
db.commit()
EOF
refuse "tampered" 1 "first problem at seq 3" "$GF" audit verify --store "$DB"

# 5. On a terminal the password is asked twice without echo (a pseudo-terminal stands in).
python3 - "$GF" "$DB" <<'EOF' || { echo "FAIL: password prompt on a terminal"; fail=1; }
import os, pty, sys, time
def run(args, answers):
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(args[0], args)
    out, pending = b"", list(answers)
    deadline = time.time() + 30
    while time.time() < deadline:
        try:
            chunk = os.read(fd, 1024)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
        if pending and out.rstrip().endswith(b":"):
            time.sleep(0.05)
            os.write(fd, pending.pop(0).encode() + b"\n")
            out += b"|"
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), out.decode(errors="replace")
gf, db = sys.argv[1], sys.argv[2]
rc, out = run([gf, "users", "add", "tty1", "--role", "viewer", "--store", db],
              ["terminal pass", "terminal pass"])
assert rc == 0 and "Password for tty1" in out and "Again" in out, (rc, out)
assert "terminal pass" not in out, "the password was echoed: " + out
rc, out = run([gf, "users", "add", "tty2", "--role", "viewer", "--store", db],
              ["terminal pass", "other pass"])
assert rc == 2 and "differ" in out, (rc, out)
EOF

exit $fail
