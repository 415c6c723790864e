// Checkpoint files (doc/checkpoint.md). A checkpoint is an uncompressed ZIP archive with
// ZIP64 records and a CRC-32 per member, whose members are NumPy .npy arrays: an .npz file,
// which numpy.load reads as it is. Member "mesolith/format" holds the text
// "mesolith-checkpoint" and "mesolith/version" the format version (kCheckpointVersion).
//
// CheckpointWriter collects named arrays (views of the scene's columns, or owned copies for
// small values) and writes them atomically: a temporary file in the same folder, flushed and
// synced, then renamed over the target, so an interrupted or failed write never leaves a
// half-written checkpoint and never damages the previous one.
//
// Checkpoint parses such a file strictly: every offset and size is checked against the file
// before it is used, every member's CRC is verified, and the .npy headers are parsed by a
// small grammar that accepts only the types mesolith writes. Anything else (truncation, a
// flipped byte, another kind of file) raises CheckpointError naming the file and what is
// wrong; the parser never reads outside its buffer (fuzzed: tests/cpp/test_checkpoint.cpp
// and tests/fuzz/).
#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "Errors.hpp"

namespace mesolith {

// A checkpoint file that cannot be written, or read back: corrupt, truncated, foreign, of
// another version, or inconsistent with the scene it is loaded into.
class CheckpointError : public StateError {
  public:
    using StateError::StateError;
};

// 2: link parameters as a material table (materials/*) and a per-link index (links/material);
// theta0 and the friction history may have 0 rows (not yet needed). Version 1 files are read too.
constexpr int64_t kCheckpointVersion = 2;
constexpr const char* kCheckpointFormat = "mesolith-checkpoint";

// Element types of the arrays (little-endian).
enum class DType : uint8_t { F8, I8, I4, U4, U1 };
std::size_t dtypeSize(DType t);
const char* dtypeDescr(DType t);  // "<f8", ...

template <class T>
struct DTypeOf;
template <>
struct DTypeOf<double> {
    static constexpr DType value = DType::F8;
};
template <>
struct DTypeOf<int64_t> {
    static constexpr DType value = DType::I8;
};
template <>
struct DTypeOf<int32_t> {
    static constexpr DType value = DType::I4;
};
template <>
struct DTypeOf<uint32_t> {
    static constexpr DType value = DType::U4;
};
template <>
struct DTypeOf<uint8_t> {
    static constexpr DType value = DType::U1;
};

uint32_t crc32(const void* data, std::size_t n, uint32_t crc = 0);

class CheckpointWriter {
  public:
    // A view of `count` elements as `rows x cols` (cols = 1: a 1-D array); the data must stay
    // valid until write() or bytes().
    template <class T, class A>
    void view(const std::string& name, const std::vector<T, A>& v, std::size_t cols = 1) {
        add(name, DTypeOf<T>::value, shapeOf(v.size(), cols), v.data(), v.size() * sizeof(T), nullptr);
    }
    // Owned copies.
    template <class T, class A>
    void copy(const std::string& name, const std::vector<T, A>& v, std::size_t cols = 1) {
        rawCopy(name, DTypeOf<T>::value, shapeOf(v.size(), cols), reinterpret_cast<const char*>(v.data()),
                v.size() * sizeof(T));
    }
    // Raw bytes of `size` bytes as type t and shape (copied).
    void rawCopy(const std::string& name, DType t, std::vector<uint64_t> shape, const char* data, std::size_t size) {
        auto buf = std::make_shared<std::string>(data, size);
        add(name, t, std::move(shape), buf->data(), buf->size(), buf);
    }
    void real(const std::string& name, double x) { copy(name, std::vector<double>{x}); }
    void integer(const std::string& name, int64_t x) { copy(name, std::vector<int64_t>{x}); }
    void text(const std::string& name, const std::string& s);
    // Strings, each followed by a NUL byte, as one uint8 array.
    void texts(const std::string& name, const std::vector<std::string>& s);
    // Names and values of a map, as "<name>/names" and "<name>/values".
    void table(const std::string& name, const std::map<std::string, double>& m);

    // Adds the other writer's members (views stay views, copies are shared).
    void merge(const CheckpointWriter& other) {
        for (auto& e : other.entries_) add(e.name, e.type, e.shape, e.data, e.size, e.owned);
    }
    bool has(const std::string& name) const;
    std::size_t count() const { return entries_.size(); }

    // Writes the archive to `path` atomically; CheckpointError (nothing at `path` changed) when
    // the folder is not writable or the disk is full.
    void write(const std::string& path) const;
    // The archive as bytes (tests, fuzzing).
    std::string bytes() const;

  private:
    struct Entry {
        std::string name;  // without ".npy"
        DType type;
        std::vector<uint64_t> shape;
        const void* data;
        std::size_t size;
        std::shared_ptr<std::string> owned;
    };
    void add(const std::string& name, DType t, std::vector<uint64_t> shape, const void* data, std::size_t size,
             std::shared_ptr<std::string> owned);
    // (count / cols), or (count / cols, cols).
    static std::vector<uint64_t> shapeOf(std::size_t count, std::size_t cols) {
        std::vector<uint64_t> shape{uint64_t(count / cols)};
        if (cols > 1) shape.push_back(cols);
        return shape;
    }
    template <class Sink>
    void emit(Sink& sink) const;
    std::vector<Entry> entries_;
};

// A parsed checkpoint: the arrays by name, with typed accessors that raise CheckpointError
// naming the member when it is missing or has another type or shape.
class Checkpoint {
  public:
    static Checkpoint fromFile(const std::string& path);
    // `what` names the source in messages.
    static Checkpoint fromBytes(std::string bytes, const std::string& what = "checkpoint");

    struct Array {
        DType type;
        std::vector<uint64_t> shape;
        std::size_t offset = 0, size = 0;  // of the data in the buffer
        uint64_t count() const {
            uint64_t n = 1;
            for (auto d : shape) n *= d;
            return n;
        }
    };

    bool has(const std::string& name) const { return arrays_.count(name) > 0; }
    std::vector<std::string> names() const;
    const std::string& source() const { return what_; }
    const Array& array(const std::string& name) const;
    // The raw little-endian bytes of an array (a.size of them).
    const char* raw(const Array& a) const { return buf_.data() + a.offset; }

    // Reads member `name` into out. rows: the expected number of rows (kAny: any); cols: the
    // expected second dimension (1: a 1-D array).
    static constexpr uint64_t kAny = ~uint64_t(0);
    template <class T, class A>
    void read(const std::string& name, std::vector<T, A>& out, uint64_t rows = kAny, std::size_t cols = 1) const {
        const Array& a = checked(name, DTypeOf<T>::value, rows, cols);
        out.resize(a.count());
        if (a.size) std::memcpy(out.data(), buf_.data() + a.offset, a.size);
    }
    template <class T>
    std::vector<T> get(const std::string& name, uint64_t rows = kAny, std::size_t cols = 1) const {
        std::vector<T> v;
        read(name, v, rows, cols);
        return v;
    }
    double real(const std::string& name) const { return get<double>(name, 1)[0]; }
    int64_t integer(const std::string& name) const { return get<int64_t>(name, 1)[0]; }
    std::string text(const std::string& name) const;
    std::vector<std::string> texts(const std::string& name) const;
    std::map<std::string, double> table(const std::string& name) const;

    [[noreturn]] void fail(const std::string& msg) const;

  private:
    const Array& checked(const std::string& name, DType t, uint64_t rows, std::size_t cols) const;
    void parse();
    std::string buf_;
    std::string what_;
    std::map<std::string, Array> arrays_;
};

}  // namespace mesolith
