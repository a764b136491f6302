#pragma once
/// @file
/// The map between gradeflow's tags and a Modbus device's data (docs/io.md): which tag is which
/// coil, discrete input, holding or input register, in which encoding (16/32-bit, signed,
/// unsigned, IEEE float, word order), with which scale and offset, read, written or both, and
/// how often each group is polled. One format serves both sides:
///  - the client's (`gradeflow run --io modbus --map FILE`): a "device" to connect to and
///    "groups" of points with a poll period; the points declare the tags the charts see;
///  - the server's (`gradeflow simulate --modbus-listen ADDR:PORT --map FILE`): "points" that
///    expose tags of the simulated plant, those marked writable for a client to write.
///
/// Values: engineering = raw · scale + offset; written: raw = (engineering − offset) / scale,
/// rounded to the nearest integer for the integer encodings and refused when it does not fit.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace gradeflow::tags {
class TagTable;
}

namespace gradeflow::io {

enum class Table : std::uint8_t { kCoil, kDiscreteInput, kHoldingRegister, kInputRegister };
const char* TableName(Table t);  ///< "coil", "discrete", "holding", "input"
/// Whether the table holds bits (coils, discrete inputs) rather than 16-bit registers.
inline bool IsBitTable(Table t) { return t == Table::kCoil || t == Table::kDiscreteInput; }
/// Whether a Modbus client can write the table (coils, holding registers).
inline bool IsWritableTable(Table t) { return t == Table::kCoil || t == Table::kHoldingRegister; }

enum class Encoding : std::uint8_t { kBool, kUint16, kInt16, kUint32, kInt32, kFloat32 };
const char* EncodingName(Encoding e);  ///< "bool", "uint16", "int16", "uint32", "int32", "float32"
/// Registers (or bits) a value takes: 1, or 2 for the 32-bit encodings.
int Width(Encoding e);

/// Of the two registers of a 32-bit value: the high word first (Modbus's big-endian
/// convention, the default) or the low word first ("word swap", common in PLCs).
enum class WordOrder : std::uint8_t { kHighFirst, kLowFirst };

/// Client: kRead points are polled, kWrite points written when their tag changes, kReadWrite
/// both (a set point the device also changes). Server: kRead points may only be read by the
/// client; kReadWrite (and kWrite) points may be written.
enum class Access : std::uint8_t { kRead, kWrite, kReadWrite };
const char* AccessName(Access a);  ///< "read", "write", "read-write"
inline bool Reads(Access a) { return a != Access::kWrite; }
inline bool Writes(Access a) { return a != Access::kRead; }

struct Point {
  std::string tag;
  Table table{Table::kHoldingRegister};
  int address{0};  ///< 0-based protocol address
  Encoding encoding{Encoding::kUint16};
  WordOrder order{WordOrder::kHighFirst};
  double scale{1}, offset{0};
  Access access{Access::kRead};
  // The tag the point declares (client side: the device's tags; server side: checked against
  // the plant's tag and not used otherwise).
  std::string unit, description;
  std::optional<double> min, max;
  int group{-1};  ///< client: the index of its group
  std::string where;  ///< "groups[1].points[3] (LIC1.sp)": for messages
};

/// A contiguous read of one table in one request (≤ 125 registers or 2000 bits).
struct ReadBlock {
  Table table{Table::kHoldingRegister};
  int address{0}, count{0};
  std::vector<int> points;  ///< the points it carries, by index into ModbusMap::points
};

struct Group {
  std::string name;
  double period{1};  ///< poll period (s)
  std::vector<int> points;     ///< by index into ModbusMap::points
  std::vector<ReadBlock> reads;  ///< the group's read points, merged into requests
};

struct Device {
  std::string host{"127.0.0.1"};
  int port{502};
  int unit{1};                  ///< the Modbus unit (slave) id
  double timeout{0.5};          ///< response timeout (s)
  double reconnect_min{0.2};    ///< back-off after a failure: from this (s) ...
  double reconnect_max{5};      ///< ... doubling up to this (s)
};

/// Server maps in `gradeflow serve` (a SCADA's view of gradeflow): whom a client's writes are
/// made as, for the role matrix and the audit trail.
struct ActsAs {
  std::string user;  ///< e.g. "scada"
  std::string role;  ///< a role name: viewer, operator, engineer, admin (checked by serve)
};

struct ModbusMap {
  Device device;              ///< client only
  std::vector<Group> groups;  ///< client only
  std::vector<Point> points;
  std::optional<ActsAs> acts_as;  ///< server only ("acts_as": {"user", "role"})
};

enum class MapRole : std::uint8_t { kClient, kServer };

/// Parses a map; `file` names it in messages. Checks everything that does not need the tags:
/// known tables, encodings and access, an encoding that fits its table (bits on coils and
/// discrete inputs only, registers elsewhere), writes only to coils and holding registers,
/// addresses within 0–65535, finite non-zero scales, positive periods, no two points sharing a
/// register or bit of one table, no tag mapped twice.
/// @returns false with every problem (one line each, "FILE: WHERE: what") in *errors.
bool ParseModbusMap(const nlohmann::json& j, MapRole role, const std::string& file, ModbusMap* out,
                    std::vector<std::string>* errors);
bool LoadModbusMap(const std::string& path, MapRole role, ModbusMap* out, std::vector<std::string>* errors);

/// Client: declares a tag for every point (type real, or bool for bool points; unit, bounds,
/// description from the point); the read-only ones (kRead) as measured by the device.
/// @returns false with a message when a tag is declared already.
bool DeclareTags(const ModbusMap& map, tags::TagTable* table, std::vector<std::string>* errors);

/// Server: every point's tag exists in `table`; a writable point's tag is not read-only there
/// (the plant measures it: no client may write it); the tag's bounds fit the encoding.
bool CheckAgainstTable(const ModbusMap& map, const tags::TagTable& table, std::vector<std::string>* errors);

/// "ADDRESS:PORT" (e.g. 127.0.0.1:1502; port 0: any free port), as --modbus-listen takes it.
/// @returns false when it is not of that form.
bool ParseListenAddress(const std::string& text, std::string* address, int* port);

// ---- Encoding ----------------------------------------------------------------------------------

/// The engineering value of a point from its registers (Width(encoding) of them) or bit.
double DecodeRegisters(const Point& p, const std::uint16_t* regs);
inline double DecodeBit(std::uint8_t bit) { return bit != 0 ? 1.0 : 0.0; }

/// The registers of an engineering value. @returns false with the reason when it does not fit
/// the encoding (out of range, not finite) or the point's bounds.
bool EncodeRegisters(const Point& p, double value, std::uint16_t* regs, std::string* why);
bool EncodeBit(const Point& p, double value, std::uint8_t* bit, std::string* why);
/// The registers of a value as a device shows it: the point's bounds not applied, a value
/// outside the encoding's range at its nearest end, NaN as 0.
void EncodeSaturated(const Point& p, double value, std::uint16_t* regs);

}  // namespace gradeflow::io
