#include "dataset/hdf5.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "dataset/error.h"

namespace dataset {
namespace {

static_assert(std::is_same_v<hid_t, std::int64_t>, "hid_t is stored as std::int64_t");

namespace fs = std::filesystem;

// Rows per chunk: 1024 rows of a 30-column table are 240 KiB, within the default chunk cache.
constexpr std::size_t kChunkRows = 1024;
// A table larger than this many values is refused when read (a foreign file's dimensions).
constexpr hsize_t kMaxValues = hsize_t{1} << 31;

// The library's own error stack is not printed (every failure becomes one exception); the setting
// is per thread in a thread-safe build. A library built without thread safety is refused: readers
// and writers run on several threads at once (estimate, score and study by default).
void Quiet() {
  static const bool threadsafe = [] {
    hbool_t ts = 0;
    return H5is_library_threadsafe(&ts) >= 0 && ts > 0;
  }();
  if (!threadsafe) {
    throw IoError(
        "libhdf5: built without thread safety (H5_HAVE_THREADSAFE); rfulab needs a thread-safe "
        "build, such as Debian's libhdf5-dev");
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// An identifier closed by `close` when it goes out of scope.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  ~Id() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  // Gives up ownership.
  hid_t Release() { return std::exchange(id_, -1); }
  bool ok() const { return id_ >= 0; }
  // Closes now; false where closing failed.
  bool Close() {
    const bool ok = id_ < 0 || !close_ || close_(std::exchange(id_, -1)) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

Id Space(int rank, const hsize_t* dims, const hsize_t* max = nullptr) {
  return Id(H5Screate_simple(rank, dims, max), H5Sclose);
}

// A variable-length UTF-8 string type.
Id StringType() {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

// "a/b/c" as "/a/b/c".
std::string Absolute(const std::string& name) {
  return name.rfind('/', 0) == 0 ? name : "/" + name;
}

bool WriteStrings(hid_t object, const char* attribute, const std::vector<std::string>& values) {
  const Id type = StringType();
  const hsize_t n = values.size();
  const Id space = Space(1, &n);
  const Id attr(H5Acreate2(object, attribute, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
  if (!attr.ok()) return false;
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  return H5Awrite(attr.get(), type.get(), ptrs.data()) >= 0;
}

// The memory layout of one phases row.
struct PhaseRecord {
  char* phase;
  double t_start_s;
  double t_end_s;
};

Id PhaseType() {
  Id t(H5Tcreate(H5T_COMPOUND, sizeof(PhaseRecord)), H5Tclose);
  const Id s = StringType();
  H5Tinsert(t.get(), "phase", HOFFSET(PhaseRecord, phase), s.get());
  H5Tinsert(t.get(), "t_start_s", HOFFSET(PhaseRecord, t_start_s), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "t_end_s", HOFFSET(PhaseRecord, t_end_s), H5T_NATIVE_DOUBLE);
  return t;
}

Id LinkCreation() {
  Id p(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(p.get(), 1);
  return p;
}

}  // namespace

std::string ColumnUnit(const std::string& column) {
  static const std::array<std::pair<const char*, const char*>, 7> kSuffixes = {{
      {"_rad_s", "rad/s"},
      {"_m_s2", "m/s^2"},
      {"_uT", "uT"},
      {"_deg", "deg"},
      {"_rad", "rad"},
      {"_s", "s"},
      {"_m", "m"},
  }};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::size_t n = std::strlen(suffix);
    if (column.size() > n && column.compare(column.size() - n, n, suffix) == 0) return unit;
  }
  return "1";
}

// ---- writing ----

Hdf5TableWriter::Hdf5TableWriter(std::int64_t dataset, std::string where, std::size_t ncols,
                                 std::size_t chunk_rows)
    : dataset_(dataset), where_(std::move(where)), ncols_(ncols), chunk_rows_(chunk_rows) {
  buffer_.reserve(chunk_rows_ * ncols_);
}

Hdf5TableWriter::~Hdf5TableWriter() {
  if (!closed_ && dataset_ >= 0) H5Dclose(dataset_);
}

void Hdf5TableWriter::Row(std::span<const double> values) {
  if (values.size() != ncols_) {
    throw std::logic_error(
        fmt::format("{}: row with {} values for {} columns", where_, values.size(), ncols_));
  }
  buffer_.insert(buffer_.end(), values.begin(), values.end());
  if (buffer_.size() >= chunk_rows_ * ncols_) Flush();
}

void Hdf5TableWriter::Flush() {
  if (buffer_.empty()) return;
  Quiet();
  const hsize_t n = buffer_.size() / ncols_;
  const std::array<hsize_t, 2> dims = {rows_ + n, ncols_};
  const std::array<hsize_t, 2> start = {rows_, 0};
  const std::array<hsize_t, 2> count = {n, ncols_};
  bool ok = H5Dset_extent(dataset_, dims.data()) >= 0;
  const Id file_space(H5Dget_space(dataset_), H5Sclose);
  const Id mem_space = Space(2, count.data());
  ok = ok && file_space.ok() && mem_space.ok() &&
       H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                           nullptr) >= 0 &&
       H5Dwrite(dataset_, H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT,
                buffer_.data()) >= 0;
  if (!ok) throw IoError(fmt::format("{}: write failed", where_));
  rows_ += n;
  buffer_.clear();
}

void Hdf5TableWriter::Close() {
  if (closed_) return;
  Flush();
  closed_ = true;
  if (H5Dclose(dataset_) < 0) throw IoError(fmt::format("{}: write failed", where_));
}

Hdf5Writer::Hdf5Writer(const fs::path& path, const StorageOptions& options)
    : path_(path), options_(options) {
  if (options.format != StorageFormat::kHdf5)
    throw std::logic_error("Hdf5Writer: storage format is not hdf5");
  options.Validate();
  Quiet();
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw IoError(fmt::format("{}: cannot create file", path.string()));
}

Hdf5Writer::~Hdf5Writer() {
  if (file_ >= 0) H5Fclose(file_);
}

std::unique_ptr<Hdf5TableWriter> Hdf5Writer::OpenTable(const std::string& name,
                                                       const std::vector<std::string>& columns) {
  Quiet();
  const std::string where = fmt::format("{}:{}", path_.string(), Absolute(name));
  const hsize_t ncols = columns.size();
  const std::array<hsize_t, 2> dims = {0, ncols};
  const std::array<hsize_t, 2> max = {H5S_UNLIMITED, ncols};
  const std::array<hsize_t, 2> chunk = {kChunkRows, std::max<hsize_t>(ncols, 1)};
  const Id space = Space(2, dims.data(), max.data());
  const Id create(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  bool ok = space.ok() && create.ok() && H5Pset_chunk(create.get(), 2, chunk.data()) >= 0;
  if (ok && options_.compression_level > 0) {
    ok = H5Pset_shuffle(create.get()) >= 0 &&
         H5Pset_deflate(create.get(), static_cast<unsigned>(options_.compression_level)) >= 0;
  }
  const Id links = LinkCreation();
  const hid_t type = options_.float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
  Id dataset(ok ? H5Dcreate2(file_, Absolute(name).c_str(), type, space.get(), links.get(),
                             create.get(), H5P_DEFAULT)
                : -1,
             H5Dclose);
  if (!dataset.ok()) throw IoError(fmt::format("{}: cannot create table", where));
  std::vector<std::string> units;
  for (const auto& c : columns) units.push_back(ColumnUnit(c));
  if (!WriteStrings(dataset.get(), "columns", columns) ||
      !WriteStrings(dataset.get(), "units", units)) {
    throw IoError(fmt::format("{}: cannot write the columns attribute", where));
  }
  return std::unique_ptr<Hdf5TableWriter>(
      new Hdf5TableWriter(dataset.Release(), where, columns.size(), kChunkRows));
}

void Hdf5Writer::WriteTable(const std::string& name, const std::vector<std::string>& columns,
                            const std::vector<std::vector<double>>& rows) {
  const auto w = OpenTable(name, columns);
  for (const auto& r : rows) w->Row(r);
  w->Close();
}

void Hdf5Writer::WritePhases(const std::string& name, const std::vector<Phase>& phases) {
  Quiet();
  const std::string where = fmt::format("{}:{}", path_.string(), Absolute(name));
  std::vector<PhaseRecord> rows;
  for (const auto& p : phases) {
    if (p.label.empty() || p.label.find_first_of(",\r\n") != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("{}: phase label \"{}\" must be non-empty without commas or line breaks",
                      where, p.label));
    }
    rows.push_back({const_cast<char*>(p.label.c_str()), p.t_start_s, p.t_end_s});
  }
  const hsize_t n = rows.size();
  const Id space = Space(1, &n);
  const Id type = PhaseType();
  const Id links = LinkCreation();
  const Id dataset(H5Dcreate2(file_, Absolute(name).c_str(), type.get(), space.get(), links.get(),
                              H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
  if (!dataset.ok() || (n > 0 && H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                          rows.data()) < 0)) {
    throw IoError(fmt::format("{}: write failed", where));
  }
}

void Hdf5Writer::Close() {
  if (file_ < 0) return;
  Quiet();
  const bool ok = H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0;
  const bool closed = H5Fclose(std::exchange(file_, -1)) >= 0;
  if (!ok || !closed) throw IoError(fmt::format("{}: write failed", path_.string()));
}

// ---- reading ----

namespace {

// The strings of attribute `attribute` of `object` (variable- or fixed-length); throws FormatError.
std::vector<std::string> ReadStrings(hid_t object, const char* attribute,
                                     const std::string& where) {
  if (H5Aexists(object, attribute) <= 0)
    throw FormatError(fmt::format("{}: attribute '{}' is missing", where, attribute));
  const Id attr(H5Aopen(object, attribute, H5P_DEFAULT), H5Aclose);
  const Id type(H5Aget_type(attr.get()), H5Tclose);
  const Id space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.ok() || !type.ok() || !space.ok() || H5Tget_class(type.get()) != H5T_STRING ||
      H5Sget_simple_extent_ndims(space.get()) != 1) {
    throw FormatError(
        fmt::format("{}: attribute '{}' is not a 1-D array of strings", where, attribute));
  }
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  if (n > 100000) {
    throw FormatError(fmt::format("{}: attribute '{}' has {} strings", where, attribute, n));
  }
  std::vector<std::string> out;
  if (H5Tis_variable_str(type.get()) > 0) {
    // In the file's character set: HDF5 does not convert between ASCII and UTF-8 strings.
    const Id mem = StringType();
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    std::vector<char*> ptrs(n, nullptr);
    if (H5Aread(attr.get(), mem.get(), ptrs.data()) < 0)
      throw FormatError(fmt::format("{}: attribute '{}' cannot be read", where, attribute));
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0 || size > 4096)
      throw FormatError(
          fmt::format("{}: attribute '{}': strings of {} bytes", where, attribute, size));
    std::vector<char> buf(n * size);
    if (H5Aread(attr.get(), type.get(), buf.data()) < 0)
      throw FormatError(fmt::format("{}: attribute '{}' cannot be read", where, attribute));
    for (hsize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * size;
      out.emplace_back(s, strnlen(s, size));
    }
  }
  for (const auto& s : out) {
    if (!ValidUtf8(s)) {
      throw FormatError(
          fmt::format("{}: attribute '{}': value '{}' is not UTF-8", where, attribute, Shown(s)));
    }
  }
  return out;
}

}  // namespace

Hdf5Reader::Hdf5Reader(const fs::path& path) : path_(path) {
  Quiet();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw FormatError(fmt::format("{}: cannot open file", path.string()));
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) {
    throw FormatError(
        fmt::format("{}: not a readable HDF5 file (another format, or truncated)", path.string()));
  }
}

Hdf5Reader::~Hdf5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool Hdf5Reader::Has(const std::string& name) const {
  Quiet();
  // H5Lexists fails where an intermediate group is missing: test each prefix.
  std::string prefix;
  std::size_t start = name.rfind('/', 0) == 0 ? 1 : 0;
  while (start <= name.size()) {
    const std::size_t slash = name.find('/', start);
    const std::size_t end = slash == std::string::npos ? name.size() : slash;
    prefix += "/" + name.substr(start, end - start);
    if (H5Lexists(file_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return H5Oexists_by_name(file_, prefix.c_str(), H5P_DEFAULT) > 0;
}

Table Hdf5Reader::ReadTable(const std::string& name, const TableRules& rules) const {
  Quiet();
  const std::string where = fmt::format("{}:{}", path_.string(), Absolute(name));
  if (!Has(name)) throw FormatError(fmt::format("{}: table is missing", where));
  const Id dataset(H5Dopen2(file_, Absolute(name).c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.ok()) throw FormatError(fmt::format("{}: is not a dataset", where));
  const Id type(H5Dget_type(dataset.get()), H5Tclose);
  if (!type.ok() || H5Tget_class(type.get()) != H5T_FLOAT)
    throw FormatError(fmt::format("{}: values are not floating point", where));
  const Id space(H5Dget_space(dataset.get()), H5Sclose);
  if (!space.ok() || H5Sget_simple_extent_ndims(space.get()) != 2)
    throw FormatError(fmt::format("{}: is not a 2-D array (rows x columns)", where));
  std::array<hsize_t, 2> dims{};
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  Table table;
  table.path = where;
  table.columns = ReadStrings(dataset.get(), "columns", where);
  if (table.columns.size() != dims[1]) {
    throw FormatError(fmt::format("{}: attribute 'columns' has {} names for {} columns", where,
                                  table.columns.size(), dims[1]));
  }
  if (dims[0] > kMaxValues / std::max<hsize_t>(dims[1], 1))
    throw FormatError(fmt::format("{}: {} x {} values is too large", where, dims[0], dims[1]));
  std::vector<double> rows(dims[0] * dims[1]);
  if (!rows.empty() &&
      H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) < 0) {
    throw FormatError(fmt::format("{}: values cannot be read (truncated file?)", where));
  }
  table.values.assign(dims[1], std::vector<double>(dims[0]));
  for (hsize_t r = 0; r < dims[0]; ++r) {
    for (hsize_t c = 0; c < dims[1]; ++c) table.values[c][r] = rows[r * dims[1] + c];
  }
  CheckTable(table, rules, where);
  return table;
}

std::vector<Phase> Hdf5Reader::ReadPhases(const std::string& name) const {
  Quiet();
  const std::string where = fmt::format("{}:{}", path_.string(), Absolute(name));
  if (!Has(name)) throw FormatError(fmt::format("{}: table is missing", where));
  const Id dataset(H5Dopen2(file_, Absolute(name).c_str(), H5P_DEFAULT), H5Dclose);
  const Id type(dataset.ok() ? H5Dget_type(dataset.get()) : -1, H5Tclose);
  const Id space(dataset.ok() ? H5Dget_space(dataset.get()) : -1, H5Sclose);
  if (!type.ok() || !space.ok() || H5Tget_class(type.get()) != H5T_COMPOUND ||
      H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Tget_member_index(type.get(), "phase") < 0 ||
      H5Tget_member_index(type.get(), "t_start_s") < 0 ||
      H5Tget_member_index(type.get(), "t_end_s") < 0) {
    throw FormatError(fmt::format(
        "{}: is not a 1-D compound table with the fields phase, t_start_s, t_end_s", where));
  }
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  if (n > 100000) throw FormatError(fmt::format("{}: {} phases is too many", where, n));
  const Id mem = PhaseType();
  std::vector<PhaseRecord> rows(n, PhaseRecord{nullptr, 0.0, 0.0});
  if (n > 0 && H5Dread(dataset.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()) < 0) {
    throw FormatError(fmt::format("{}: phases cannot be read (not strings and numbers?)", where));
  }
  std::vector<Phase> out;
  for (hsize_t i = 0; i < n; ++i)
    out.push_back({rows[i].phase ? rows[i].phase : "", rows[i].t_start_s, rows[i].t_end_s});
  if (n > 0) H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, rows.data());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Phase& p = out[i];
    if (p.label.empty() || !ValidUtf8(p.label)) {
      throw FormatError(fmt::format("{}: row {}: phase '{}' is empty or not UTF-8", where, i + 1,
                                    Shown(p.label)));
    }
    if (!std::isfinite(p.t_start_s) || !std::isfinite(p.t_end_s)) {
      throw FormatError(fmt::format("{}: row {}: times '{}', '{}' are not finite numbers", where,
                                    i + 1, FormatNumber(p.t_start_s), FormatNumber(p.t_end_s)));
    }
    if (!(p.t_end_s >= p.t_start_s)) {
      throw FormatError(fmt::format("{}: row {}: phase '{}' ends ({}) before it starts ({})", where,
                                    i + 1, Shown(p.label), FormatNumber(p.t_end_s),
                                    FormatNumber(p.t_start_s)));
    }
  }
  return out;
}

std::vector<std::string> Hdf5Reader::List(const std::string& group) const {
  Quiet();
  std::vector<std::string> names;
  const std::string path = group.empty() ? "/" : Absolute(group);
  if (!group.empty() && !Has(group)) return names;
  const Id g(H5Gopen2(file_, path.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) return names;
  H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace dataset
