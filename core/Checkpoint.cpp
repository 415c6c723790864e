#include "Checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <set>

namespace mesolith {

namespace {

// ZIP record signatures and the fixed date written (1980-01-01 00:00: files are
// reproducible byte for byte).
constexpr uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50,
                   kZip64EndSig = 0x06064b50, kZip64LocatorSig = 0x07064b50;
constexpr uint16_t kVersion = 45;  // 4.5: ZIP64
constexpr uint16_t kDosDate = (0 << 9) | (1 << 5) | 1, kDosTime = 0;
constexpr uint32_t kMax32 = 0xFFFFFFFFu;
constexpr uint16_t kPaddingId = 0xD935;  // an extra field readers skip: alignment padding

// CRC-32 (ISO 3309, as ZIP uses it) by slicing-by-8: eight tables, eight bytes per step
// (about 5x the byte-at-a-time loop; checkpoints of a million particles are ~750 MB).
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
const CrcTables& crcTables() {
    static const CrcTables t = [] {
        CrcTables t{};
        for (uint32_t n = 0; n < 256; ++n) {
            uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[0][n] = c;
        }
        for (uint32_t n = 0; n < 256; ++n)
            for (int k = 1; k < 8; ++k) t[k][n] = (t[k - 1][n] >> 8) ^ t[0][t[k - 1][n] & 0xFF];
        return t;
    }();
    return t;
}

void put16(std::string& s, uint16_t v) {
    s.push_back(char(v & 0xFF));
    s.push_back(char(v >> 8));
}
void put32(std::string& s, uint32_t v) {
    for (int k = 0; k < 4; ++k) s.push_back(char((v >> (8 * k)) & 0xFF));
}
void put64(std::string& s, uint64_t v) {
    for (int k = 0; k < 8; ++k) s.push_back(char((v >> (8 * k)) & 0xFF));
}

// The .npy header (format 1.0) of an array, padded so that the data starts 64-byte aligned.
std::string npyHeader(DType t, const std::vector<uint64_t>& shape) {
    std::string dict = std::string("{'descr': '") + dtypeDescr(t) + "', 'fortran_order': False, 'shape': (";
    for (std::size_t k = 0; k < shape.size(); ++k) dict += (k ? ", " : "") + std::to_string(shape[k]);
    if (shape.size() == 1) dict += ",";
    dict += "), }";
    std::size_t total = 10 + dict.size() + 1;
    dict.append((64 - total % 64) % 64, ' ');
    dict += '\n';
    std::string h("\x93NUMPY\x01\x00", 8);
    put16(h, uint16_t(dict.size()));
    return h + dict;
}

struct FileSink {
    std::FILE* f;
    const std::string& tmp;
    uint64_t offset = 0;
    void put(const void* p, std::size_t n) {
        if (n && std::fwrite(p, 1, n, f) != n)
            throw CheckpointError("writing '" + tmp + "' failed: " + std::strerror(errno));
        offset += n;
    }
};

struct StringSink {
    std::string out;
    uint64_t offset = 0;
    void put(const void* p, std::size_t n) {
        out.append(static_cast<const char*>(p), n);
        offset += n;
    }
};

}  // namespace

std::size_t dtypeSize(DType t) {
    switch (t) {
        case DType::F8:
        case DType::I8: return 8;
        case DType::I4:
        case DType::U4: return 4;
        case DType::U1: return 1;
    }
    return 1;
}

const char* dtypeDescr(DType t) {
    switch (t) {
        case DType::F8: return "<f8";
        case DType::I8: return "<i8";
        case DType::I4: return "<i4";
        case DType::U4: return "<u4";
        case DType::U1: return "|u1";
    }
    return "?";
}

uint32_t crc32(const void* data, std::size_t n, uint32_t crc) {
    const auto& t = crcTables();
    const auto* p = static_cast<const unsigned char*>(data);
    crc = ~crc;
    for (; n >= 8; n -= 8, p += 8) {
        const uint32_t lo = (uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24) ^ crc;
        crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][p[4]] ^
              t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
    }
    for (; n > 0; --n, ++p) crc = t[0][(crc ^ *p) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

// ---- writer --------------------------------------------------------------------------

void CheckpointWriter::add(const std::string& name, DType t, std::vector<uint64_t> shape, const void* data,
                           std::size_t size, std::shared_ptr<std::string> owned) {
    if (has(name)) throw StateError("checkpoint: member '" + name + "' written twice");
    entries_.push_back(Entry{name, t, std::move(shape), data, size, std::move(owned)});
}

bool CheckpointWriter::has(const std::string& name) const {
    for (auto& e : entries_)
        if (e.name == name) return true;
    return false;
}

void CheckpointWriter::text(const std::string& name, const std::string& s) {
    copy(name, std::vector<uint8_t>(s.begin(), s.end()));
}

void CheckpointWriter::texts(const std::string& name, const std::vector<std::string>& s) {
    std::vector<uint8_t> b;
    for (auto& x : s) {
        if (x.find('\0') != std::string::npos)
            throw StateError("checkpoint: a name in '" + name + "' contains a NUL character");
        b.insert(b.end(), x.begin(), x.end());
        b.push_back(0);
    }
    copy(name, b);
}

void CheckpointWriter::table(const std::string& name, const std::map<std::string, double>& m) {
    std::vector<std::string> names;
    std::vector<double> values;
    for (auto& [k, v] : m) {
        names.push_back(k);
        values.push_back(v);
    }
    texts(name + "/names", names);
    copy(name + "/values", values);
}

template <class Sink>
void CheckpointWriter::emit(Sink& sink) const {
    struct Central {
        std::string name;
        uint32_t crc;
        uint64_t size, offset;
    };
    std::vector<Central> central;
    for (auto& e : entries_) {
        const std::string header = npyHeader(e.type, e.shape);
        const std::string name = e.name + ".npy";
        const uint32_t crc = crc32(e.data, e.size, crc32(header.data(), header.size()));
        const uint64_t size = header.size() + e.size;
        central.push_back({name, crc, size, sink.offset});
        std::string h;
        put32(h, kLocalSig);
        put16(h, kVersion);
        put16(h, 0);  // flags
        put16(h, 0);  // stored
        put16(h, kDosTime);
        put16(h, kDosDate);
        put32(h, crc);
        put32(h, kMax32);  // sizes in the ZIP64 extra field
        put32(h, kMax32);
        // A padding field after the ZIP64 one puts the array data 64-byte aligned in the file
        // (the .npy header is a multiple of 64 bytes), so a reader may map it in place.
        const uint64_t pad = (64 - (sink.offset + 30 + name.size() + 20 + 4) % 64) % 64;
        put16(h, uint16_t(name.size()));
        put16(h, uint16_t(20 + 4 + pad));
        h += name;
        put16(h, 0x0001);
        put16(h, 16);
        put64(h, size);
        put64(h, size);
        put16(h, kPaddingId);
        put16(h, uint16_t(pad));
        h.append(pad, '\0');
        h += header;
        sink.put(h.data(), h.size());
        sink.put(e.data, e.size);
    }
    const uint64_t cdOffset = sink.offset;
    std::string cd;
    for (auto& c : central) {
        put32(cd, kCentralSig);
        put16(cd, kVersion);  // made by
        put16(cd, kVersion);  // needed
        put16(cd, 0);
        put16(cd, 0);
        put16(cd, kDosTime);
        put16(cd, kDosDate);
        put32(cd, c.crc);
        put32(cd, kMax32);
        put32(cd, kMax32);
        put16(cd, uint16_t(c.name.size()));
        put16(cd, 28);
        put16(cd, 0);  // comment
        put16(cd, 0);  // disk
        put16(cd, 0);  // internal attributes
        put32(cd, 0);  // external attributes
        put32(cd, kMax32);
        cd += c.name;
        put16(cd, 0x0001);
        put16(cd, 24);
        put64(cd, c.size);
        put64(cd, c.size);
        put64(cd, c.offset);
    }
    const uint64_t zip64End = cdOffset + cd.size();
    put32(cd, kZip64EndSig);
    put64(cd, 44);
    put16(cd, kVersion);
    put16(cd, kVersion);
    put32(cd, 0);
    put32(cd, 0);
    put64(cd, central.size());
    put64(cd, central.size());
    put64(cd, zip64End - cdOffset);
    put64(cd, cdOffset);
    put32(cd, kZip64LocatorSig);
    put32(cd, 0);
    put64(cd, zip64End);
    put32(cd, 1);
    put32(cd, kEndSig);
    put16(cd, 0);
    put16(cd, 0);
    put16(cd, 0xFFFF);
    put16(cd, 0xFFFF);
    put32(cd, kMax32);
    put32(cd, kMax32);
    put16(cd, 0);
    sink.put(cd.data(), cd.size());
}

std::string CheckpointWriter::bytes() const {
    StringSink s;
    emit(s);
    return std::move(s.out);
}

void CheckpointWriter::write(const std::string& path) const {
    if (path.empty()) throw ParameterError("checkpoint path is empty");
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    const std::string advice = "; the scene in memory is unchanged: save it to another place";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw CheckpointError("cannot write checkpoint '" + path + "': " + std::strerror(errno) + advice);
    try {
        std::setvbuf(f, nullptr, _IOFBF, 1 << 20);
        FileSink sink{f, tmp};
        emit(sink);
        if (std::fflush(f) != 0) throw CheckpointError("writing '" + tmp + "' failed: " + std::strerror(errno));
        if (::fsync(::fileno(f)) != 0 && errno != EINVAL)
            throw CheckpointError("syncing '" + tmp + "' failed: " + std::strerror(errno));
        std::FILE* g = f;
        f = nullptr;
        if (std::fclose(g) != 0) throw CheckpointError("closing '" + tmp + "' failed: " + std::strerror(errno));
        if (std::rename(tmp.c_str(), path.c_str()) != 0)
            throw CheckpointError("renaming '" + tmp + "' to '" + path + "' failed: " + std::strerror(errno));
    } catch (const CheckpointError& e) {
        if (f) std::fclose(f);
        std::remove(tmp.c_str());
        throw CheckpointError(std::string("cannot write checkpoint '") + path + "': " + e.what() + advice);
    }
    // The rename itself reaches the disk with the folder.
    const std::size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
    int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
        (void)::fsync(fd);
        ::close(fd);
    }
}

// ---- reader --------------------------------------------------------------------------

void Checkpoint::fail(const std::string& msg) const { throw CheckpointError(what_ + ": " + msg); }

Checkpoint Checkpoint::fromFile(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw CheckpointError("cannot open checkpoint '" + path + "': " + std::strerror(errno));
    struct stat st;
    if (::fstat(::fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        std::fclose(f);
        throw CheckpointError("cannot read checkpoint '" + path + "': not a regular file");
    }
    std::string buf;
    buf.reserve(std::size_t(st.st_size));
    char chunk[1 << 16];
    std::size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.append(chunk, n);
    const bool bad = std::ferror(f);
    std::fclose(f);
    if (bad) throw CheckpointError("cannot read checkpoint '" + path + "': " + std::strerror(errno));
    return fromBytes(std::move(buf), "checkpoint '" + path + "'");
}

Checkpoint Checkpoint::fromBytes(std::string bytes, const std::string& what) {
    Checkpoint c;
    c.buf_ = std::move(bytes);
    c.what_ = what;
    c.parse();
    return c;
}

namespace {

// Bounds-checked little-endian reads from the buffer.
struct Bytes {
    const std::string& b;
    const Checkpoint& c;
    void need(uint64_t off, uint64_t len, const char* what) const {
        if (off > b.size() || len > b.size() - off)
            c.fail(std::string("truncated or corrupt (") + what + " lies outside the file)");
    }
    uint64_t le(uint64_t off, int n, const char* what) const {
        need(off, uint64_t(n), what);
        uint64_t v = 0;
        for (int k = n - 1; k >= 0; --k) v = (v << 8) | uint8_t(b[off + uint64_t(k)]);
        return v;
    }
};

// The dictionary of an .npy header: {'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }
struct NpyDict {
    std::string descr;
    bool fortran = false, haveDescr = false, haveOrder = false, haveShape = false;
    std::vector<uint64_t> shape;
};

bool parseNpyDict(const std::string& h, NpyDict& d) {
    std::size_t p = 0;
    auto ws = [&] {
        while (p < h.size() && (h[p] == ' ' || h[p] == '\n' || h[p] == '\t')) ++p;
    };
    auto quoted = [&](std::string& out) {
        if (p >= h.size() || (h[p] != '\'' && h[p] != '"')) return false;
        const char q = h[p++];
        const std::size_t e = h.find(q, p);
        if (e == std::string::npos || e - p > 64) return false;
        out = h.substr(p, e - p);
        p = e + 1;
        return true;
    };
    ws();
    if (p >= h.size() || h[p++] != '{') return false;
    for (int items = 0;; ++items) {
        ws();
        if (p < h.size() && h[p] == '}') {
            ++p;
            break;
        }
        if (items >= 3) return false;
        std::string key;
        if (!quoted(key)) return false;
        ws();
        if (p >= h.size() || h[p++] != ':') return false;
        ws();
        if (key == "descr" && !d.haveDescr) {
            if (!quoted(d.descr)) return false;
            d.haveDescr = true;
        } else if (key == "fortran_order" && !d.haveOrder) {
            if (h.compare(p, 4, "True") == 0) {
                d.fortran = true;
                p += 4;
            } else if (h.compare(p, 5, "False") == 0) {
                p += 5;
            } else
                return false;
            d.haveOrder = true;
        } else if (key == "shape" && !d.haveShape) {
            if (p >= h.size() || h[p++] != '(') return false;
            for (;;) {
                ws();
                if (p < h.size() && h[p] == ')') {
                    ++p;
                    break;
                }
                if (d.shape.size() >= 8 || p >= h.size() || h[p] < '0' || h[p] > '9') return false;
                uint64_t v = 0;
                int digits = 0;
                while (p < h.size() && h[p] >= '0' && h[p] <= '9') {
                    if (++digits > 18) return false;
                    v = v * 10 + uint64_t(h[p++] - '0');
                }
                d.shape.push_back(v);
                ws();
                if (p < h.size() && h[p] == ',') ++p;
                else if (!(p < h.size() && h[p] == ')'))
                    return false;
            }
            d.haveShape = true;
        } else
            return false;
        ws();
        if (p < h.size() && h[p] == ',') ++p;
        else if (!(p < h.size() && h[p] == '}'))
            return false;
    }
    ws();
    return p == h.size() && d.haveDescr && d.haveOrder && d.haveShape;
}

}  // namespace

void Checkpoint::parse() {
    const Bytes r{buf_, *this};
    const uint64_t n = buf_.size();
    if (n < 22) fail("not a checkpoint: " + std::to_string(n) + " bytes, too short for a ZIP archive");
    // End of central directory: the last 22 bytes, or before a comment of up to 65535 bytes.
    uint64_t eocd = ~uint64_t(0);
    for (uint64_t p = n - 22, lo = n > 22 + 65535 ? n - 22 - 65535 : 0;; --p) {
        if (r.le(p, 4, "end record") == kEndSig) {
            eocd = p;
            break;
        }
        if (p == lo) break;
    }
    if (eocd == ~uint64_t(0))
        fail("not a checkpoint: no ZIP end record (the file is truncated, or another kind of file)");
    uint64_t entries = r.le(eocd + 10, 2, "end record"), cdSize = r.le(eocd + 12, 4, "end record"),
             cdOffset = r.le(eocd + 16, 4, "end record");
    if (r.le(eocd + 4, 2, "end record") != 0 || r.le(eocd + 6, 2, "end record") != 0)
        fail("multi-volume ZIP archives are not checkpoints");
    if (entries == 0xFFFF || cdSize == kMax32 || cdOffset == kMax32) {
        if (eocd < 20) fail("truncated or corrupt (ZIP64 locator missing)");
        const uint64_t loc = eocd - 20;
        if (r.le(loc, 4, "ZIP64 locator") != kZip64LocatorSig) fail("truncated or corrupt (ZIP64 locator missing)");
        const uint64_t z = r.le(loc + 8, 8, "ZIP64 locator");
        if (z > loc || loc - z < 56) fail("truncated or corrupt (ZIP64 end record misplaced)");
        if (r.le(z, 4, "ZIP64 end record") != kZip64EndSig) fail("truncated or corrupt (no ZIP64 end record)");
        entries = r.le(z + 32, 8, "ZIP64 end record");
        cdSize = r.le(z + 40, 8, "ZIP64 end record");
        cdOffset = r.le(z + 48, 8, "ZIP64 end record");
    }
    r.need(cdOffset, cdSize, "central directory");
    if (entries > cdSize / 46) fail("truncated or corrupt (central directory too short for its entries)");
    uint64_t p = cdOffset;
    const uint64_t cdEnd = cdOffset + cdSize;
    for (uint64_t e = 0; e < entries; ++e) {
        if (cdEnd - p < 46 || r.le(p, 4, "directory entry") != kCentralSig)
            fail("truncated or corrupt (bad central directory entry " + std::to_string(e) + ")");
        const uint64_t flags = r.le(p + 8, 2, "directory entry"), method = r.le(p + 10, 2, "directory entry");
        const uint32_t crc = uint32_t(r.le(p + 16, 4, "directory entry"));
        uint64_t csize = r.le(p + 20, 4, "directory entry"), usize = r.le(p + 24, 4, "directory entry");
        const uint64_t nlen = r.le(p + 28, 2, "directory entry"), xlen = r.le(p + 30, 2, "directory entry"),
                       clen = r.le(p + 32, 2, "directory entry");
        uint64_t local = r.le(p + 42, 4, "directory entry");
        if (cdEnd - p - 46 < nlen + xlen + clen) fail("truncated or corrupt (central directory entry overruns)");
        const std::string zname = buf_.substr(p + 46, nlen);
        bool gotU = usize != kMax32, gotC = csize != kMax32, gotL = local != kMax32;
        for (uint64_t q = p + 46 + nlen, end = q + xlen; q + 4 <= end;) {
            const uint64_t id = r.le(q, 2, "extra field"), sz = r.le(q + 2, 2, "extra field");
            if (end - q - 4 < sz) fail("truncated or corrupt (extra field of '" + zname + "' overruns)");
            if (id == 0x0001) {
                uint64_t f = q + 4, fe = f + sz;
                auto take = [&](uint64_t& v, bool& got) {
                    if (got) return;
                    if (fe - f < 8) fail("truncated or corrupt (ZIP64 field of '" + zname + "')");
                    v = r.le(f, 8, "ZIP64 field");
                    f += 8;
                    got = true;
                };
                take(usize, gotU);
                take(csize, gotC);
                take(local, gotL);
            }
            q += 4 + sz;
        }
        if (!gotU || !gotC || !gotL) fail("truncated or corrupt (ZIP64 sizes of '" + zname + "' missing)");
        if (flags & 1) fail("member '" + zname + "' is encrypted");
        if (method != 0 || csize != usize)
            fail("member '" + zname + "' is compressed; checkpoints are stored uncompressed (not np.savez_compressed)");
        r.need(local, 30, "local header");
        if (r.le(local, 4, "local header") != kLocalSig)
            fail("truncated or corrupt (no local header for '" + zname + "')");
        const uint64_t lnlen = r.le(local + 26, 2, "local header"), lxlen = r.le(local + 28, 2, "local header");
        r.need(local + 30, lnlen, "local header name");
        if (buf_.compare(local + 30, lnlen, zname) != 0)
            fail("corrupt (local and central names of '" + zname + "' differ)");
        const uint64_t data = local + 30 + lnlen + lxlen;
        r.need(data, usize, "member data");
#ifndef MESOLITH_FUZZING_BUILD  // the fuzzer's build skips the check, to reach the layers behind it
        if (crc32(buf_.data() + data, usize) != crc)
            fail("member '" + zname + "' fails its CRC-32 check (the file is corrupt)");
#else
        (void)crc;
#endif
        if (zname.size() < 5 || zname.compare(zname.size() - 4, 4, ".npy") != 0)
            fail("member '" + zname + "' is not a .npy array: not a mesolith checkpoint");
        const std::string name = zname.substr(0, zname.size() - 4);
        if (arrays_.count(name)) fail("member '" + zname + "' appears twice");
        // The .npy header.
        if (usize < 10 || buf_.compare(data, 6, "\x93NUMPY") != 0) fail("member '" + zname + "' is not a .npy array");
        const int major = uint8_t(buf_[data + 6]);
        uint64_t hlen, hstart;
        if (major == 1) {
            hlen = r.le(data + 8, 2, "npy header");
            hstart = 10;
        } else if (major == 2 || major == 3) {
            if (usize < 12) fail("member '" + zname + "': truncated .npy header");
            hlen = r.le(data + 8, 4, "npy header");
            hstart = 12;
        } else
            fail("member '" + zname + "': .npy format version " + std::to_string(major) + " is not supported");
        if (usize - hstart < hlen) fail("member '" + zname + "': truncated .npy header");
        NpyDict d;
        if (!parseNpyDict(buf_.substr(data + hstart, hlen), d))
            fail("member '" + zname + "': malformed .npy header");
        Array a;
        bool known = false;
        for (DType t : {DType::F8, DType::I8, DType::I4, DType::U4, DType::U1})
            if (d.descr == dtypeDescr(t) || (t == DType::U1 && d.descr == "<u1")) {
                a.type = t;
                known = true;
            }
        if (!known) fail("member '" + zname + "' has element type '" + d.descr + "', not one mesolith writes");
        if (d.fortran && d.shape.size() > 1) fail("member '" + zname + "' is in Fortran order");
        a.shape = d.shape;
        uint64_t count = 1;
        for (uint64_t dim : d.shape)
            if (__builtin_mul_overflow(count, dim, &count)) fail("member '" + zname + "': shape overflows");
        uint64_t bytes;
        if (__builtin_mul_overflow(count, uint64_t(dtypeSize(a.type)), &bytes) || bytes != usize - hstart - hlen)
            fail("member '" + zname + "': its data size does not match its shape (truncated or corrupt)");
        a.offset = data + hstart + hlen;
        a.size = bytes;
        arrays_.emplace(name, a);
        p += 46 + nlen + xlen + clen;
    }
    if (!has("mesolith/format") || text("mesolith/format") != kCheckpointFormat)
        fail("not a mesolith checkpoint (no 'mesolith/format' member)");
    const int64_t v = integer("mesolith/version");
    if (v < 1 || v > kCheckpointVersion)
        fail("format version " + std::to_string(v) + " is not supported by this mesolith (it reads versions 1 to " +
             std::to_string(kCheckpointVersion) + ")");
}

std::vector<std::string> Checkpoint::names() const {
    std::vector<std::string> out;
    for (auto& kv : arrays_) out.push_back(kv.first);
    return out;
}

const Checkpoint::Array& Checkpoint::array(const std::string& name) const {
    auto it = arrays_.find(name);
    if (it == arrays_.end()) fail("member '" + name + "' is missing");
    return it->second;
}

const Checkpoint::Array& Checkpoint::checked(const std::string& name, DType t, uint64_t rows, std::size_t cols) const {
    const Array& a = array(name);
    if (a.type != t)
        fail("member '" + name + "' has type " + dtypeDescr(a.type) + ", expected " + dtypeDescr(t));
    const bool shapeOk = cols == 1 ? (a.shape.size() == 1 || (a.shape.empty() && rows == 1))
                                   : (a.shape.size() == 2 && a.shape[1] == cols);
    if (!shapeOk) fail("member '" + name + "' has the wrong number of dimensions");
    const uint64_t r = a.shape.empty() ? 1 : a.shape[0];
    if (rows != kAny && r != rows)
        fail("member '" + name + "' has " + std::to_string(r) + " rows, expected " + std::to_string(rows));
    return a;
}

std::string Checkpoint::text(const std::string& name) const {
    const Array& a = checked(name, DType::U1, kAny, 1);
    return buf_.substr(a.offset, a.size);
}

std::vector<std::string> Checkpoint::texts(const std::string& name) const {
    const std::string s = text(name);
    if (!s.empty() && s.back() != '\0') fail("member '" + name + "' is not a list of names");
    std::vector<std::string> out;
    for (std::size_t p = 0; p < s.size();) {
        const std::size_t e = s.find('\0', p);
        out.push_back(s.substr(p, e - p));
        p = e + 1;
    }
    return out;
}

std::map<std::string, double> Checkpoint::table(const std::string& name) const {
    const auto names = texts(name + "/names");
    const auto values = get<double>(name + "/values", names.size());
    std::map<std::string, double> m;
    for (std::size_t k = 0; k < names.size(); ++k)
        if (!m.emplace(names[k], values[k]).second) fail("member '" + name + "/names' repeats '" + names[k] + "'");
    return m;
}

}  // namespace mesolith
