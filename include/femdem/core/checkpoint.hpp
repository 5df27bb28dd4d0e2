#pragma once
/// \file core/checkpoint.hpp
/// The checkpoint format: a run's state as bytes that a later process restores to the same bits.
///
///     "FEMDEMCK"  u32 version  u32 dimension  string policies
///     u64 n_labels, n × (string key, string value)    what the state belongs to (scene digests)
///     i64 step  f64 time                             for messages, without reading the state
///     u64 payload bytes  u64 payload FNV-1a hash  payload
///
/// The payload is written by one `serialize(Archive&)` per component, the same function for
/// saving and restoring (CheckpointWriter and CheckpointReader are its two archives): a component
/// lists its state members once, `ar(x_, v_, history_)`, so that the two directions cannot drift.
/// Plain data (numbers, Eigen fixed-size vectors, structs of them) is copied as bytes; vectors,
/// strings, optionals and tuples are written with their sizes; a class with a serialize member
/// is asked for its own. Integers are host-endian: a checkpoint is restored on the machine kind
/// that wrote it (the header's magic tells another byte order as corruption).
#include "femdem/core/error.hpp"

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace femdem {

/// What a checkpoint belongs to: (key, value) pairs that the restoring side compares with its
/// own (femdem's driver: one digest per scene table, the mesh's and the particle files' bytes).
using CheckpointLabels = std::vector<std::pair<std::string, std::string>>;

struct CheckpointHeader {
  static constexpr std::string_view magic = "FEMDEMCK";
  static constexpr std::uint32_t current_version = 7;  // 2: the Simulator saved part by part (Solid, NodeSet, StableStepBound, Converter); 3: face contacts saved beside the detector; 4: 3D blocks include Hex8R (hourglass resultants), the ledger its hourglass energy; 5: the contact detector keeps its reachable facets; 6: the elements' parts on ranks, the count of balances, the balance's state digests and its yield-cost fit; 7: the nodes' works, the ledger's booked terms and exact running sums
  std::uint32_t version = current_version;
  std::uint32_t dimension = 0;
  std::string policies;  ///< the Simulator's type: dimension, material, contact law, conversion rule, damping
  CheckpointLabels labels;
  std::int64_t step = 0;
  double time = 0;
  /// The label's value, or nullptr.
  [[nodiscard]] const std::string* label(std::string_view key) const {
    for (const auto& [k, v] : labels)
      if (k == key) return &v;
    return nullptr;
  }
};

namespace detail {
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsTupleLike : std::false_type {};
template <class... T>
struct IsTupleLike<std::tuple<T...>> : std::true_type {};
template <class A, class B>
struct IsTupleLike<std::pair<A, B>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

template <class T, class Archive>
concept SerializesItself = requires(T& t, Archive& ar) { t.serialize(ar); };

/// Copied as bytes: trivially copyable types, and plain structs of them that merely declare
/// copy operations (Eigen's fixed-size matrices), also derived ones (a contact law's History
/// extends ContactHistory: not standard layout, still plain bytes). Containers, pointers and
/// polymorphic types are not.
template <class T>
constexpr bool plain_data_v =
    !std::is_pointer_v<T> && !std::is_member_pointer_v<T> && !IsVector<T>::value && !IsOptional<T>::value &&
    !std::is_same_v<T, std::string> &&
    (std::is_trivially_copyable_v<T> || (std::is_trivially_destructible_v<T> && !std::is_polymorphic_v<T> &&
                                          (std::is_standard_layout_v<T> || std::is_class_v<T>)));

/// FNV-1a, 64 bits: detects a damaged or truncated payload (not an adversary).
inline std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
}  // namespace detail

/// The saving archive: appends each value's bytes.
class CheckpointWriter {
 public:
  static constexpr bool loading = false;
  template <class... T>
  void operator()(T&... values) {
    (put(values), ...);
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }
  [[nodiscard]] std::string take() { return std::move(bytes_); }

  template <class T>
  void put(const T& v) {
    using U = std::remove_cv_t<T>;
    if constexpr (detail::SerializesItself<U, CheckpointWriter>) {
      const_cast<U&>(v).serialize(*this);  // serialize() only reads its members when saving
    } else if constexpr (std::is_same_v<U, std::string>) {
      put(std::uint64_t(v.size()));
      bytes_.append(v);
    } else if constexpr (detail::IsVector<U>::value) {
      using E = typename U::value_type;
      put(std::uint64_t(v.size()));
      if constexpr (detail::plain_data_v<E> && !detail::SerializesItself<E, CheckpointWriter>)
        append(v.data(), v.size() * sizeof(E));
      else
        for (const auto& e : v) put(e);
    } else if constexpr (detail::IsOptional<U>::value) {
      put(std::uint8_t(v.has_value()));
      if (v) put(*v);
    } else if constexpr (detail::IsTupleLike<U>::value) {
      std::apply([&](const auto&... e) { (put(e), ...); }, v);
    } else if constexpr (detail::IsArray<U>::value && !detail::plain_data_v<U>) {
      for (const auto& e : v) put(e);
    } else {
      static_assert(detail::plain_data_v<U>,
                    "femdem::CheckpointWriter: this type is neither plain data nor a container of it; give it "
                    "`template <class Archive> void serialize(Archive& ar) { ar(member, ...); }`");
      append(&v, sizeof(U));
    }
  }

 private:
  void append(const void* p, std::size_t n) {
    if (n > 0) bytes_.append(static_cast<const char*>(p), n);
  }
  std::string bytes_;
};

/// The restoring archive: reads each value back, refusing (InputError naming the source) a
/// payload that ends early or claims more elements than it holds.
class CheckpointReader {
 public:
  static constexpr bool loading = true;
  CheckpointReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  template <class... T>
  void operator()(T&... values) {
    (get(values), ...);
  }
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  /// Throws unless every byte was read.
  void expect_end() const {
    if (remaining() != 0) fail(fmt::format("{} bytes are left after the state", remaining()));
  }
  /// Throws unless a restored count matches the model it is restored into.
  void expect_size(std::string_view what, std::size_t got, std::size_t expected) const {
    if (got != expected)
      throw InputError(source_, fmt::format("the checkpoint holds {} {} where this model has {}", got, what, expected),
                       "restore a checkpoint into the model (scene) that wrote it");
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(source_, "the checkpoint is damaged: " + what,
                     "use another checkpoint (the run keeps the last [output] checkpoint_keep of them)");
  }

  template <class T>
  void get(T& v) {
    if constexpr (detail::SerializesItself<T, CheckpointReader>) {
      v.serialize(*this);
    } else if constexpr (std::is_same_v<T, std::string>) {
      const std::size_t n = count(1);
      v.assign(bytes_.data() + pos_, n);
      pos_ += n;
    } else if constexpr (detail::IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (detail::plain_data_v<E> && !detail::SerializesItself<E, CheckpointReader>) {
        const std::size_t n = count(sizeof(E));
        v.resize(n);
        take(v.data(), n * sizeof(E));
      } else {
        const std::size_t n = count(1);
        v.clear();
        v.reserve(n);
        for (std::size_t i = 0; i < n; ++i) get(v.emplace_back());
      }
    } else if constexpr (detail::IsOptional<T>::value) {
      std::uint8_t has = 0;
      get(has);
      if (has > 1) fail("an optional value's flag is not 0 or 1");
      if (has) get(v.emplace());
      else v.reset();
    } else if constexpr (detail::IsTupleLike<T>::value) {
      std::apply([&](auto&... e) { (get(e), ...); }, v);
    } else if constexpr (detail::IsArray<T>::value && !detail::plain_data_v<T>) {
      for (auto& e : v) get(e);
    } else {
      static_assert(detail::plain_data_v<T>,
                    "femdem::CheckpointReader: this type is neither plain data nor a container of it; give it "
                    "`template <class Archive> void serialize(Archive& ar) { ar(member, ...); }`");
      take(&v, sizeof(T));
    }
  }

 private:
  /// A stored element count, checked against the bytes left (each element takes at least `size`).
  std::size_t count(std::size_t size) {
    std::uint64_t n = 0;
    get(n);
    if (n > remaining() / std::max<std::size_t>(size, 1))
      fail(fmt::format("a length of {} is more than the {} bytes left", n, remaining()));
    return std::size_t(n);
  }
  void take(void* p, std::size_t n) {
    if (n > remaining()) fail(fmt::format("it ends {} bytes early", n - remaining()));
    if (n > 0) std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  std::string_view bytes_;
  std::size_t pos_ = 0;
  std::string source_;
};

/// The header followed by the payload, as the file holds them.
inline std::string frame_checkpoint(const CheckpointHeader& h, std::string_view payload) {
  CheckpointWriter w;
  std::string magic(CheckpointHeader::magic);
  for (char c : magic) w.put(c);
  w.put(h.version);
  w.put(h.dimension);
  w.put(h.policies);
  w.put(h.labels);
  w.put(h.step);
  w.put(h.time);
  w.put(std::uint64_t(payload.size()));
  w.put(detail::fnv1a(payload));
  std::string out = w.take();
  out.append(payload);
  return out;
}

/// A checkpoint file's header and payload, checked: its magic, version, length and hash.
struct CheckpointContents {
  CheckpointHeader header;
  std::string_view payload;  ///< a view into the bytes given to read_checkpoint()
};

/// Reads the framing of a checkpoint (source: its file, for messages). Throws InputError for a
/// file that is not a checkpoint, one of another format version, truncated or damaged.
inline CheckpointContents read_checkpoint(std::string_view bytes, const std::string& source) {
  const auto magic = CheckpointHeader::magic;
  if (bytes.size() < magic.size() || bytes.substr(0, magic.size()) != magic)
    throw InputError(source, "is not a femdem checkpoint (no FEMDEMCK at its start)",
                     "give a file from an output directory's checkpoints/ folder");
  CheckpointReader r(bytes.substr(magic.size()), source);
  CheckpointContents c;
  r(c.header.version);
  if (c.header.version != CheckpointHeader::current_version)
    throw InputError(source,
                     fmt::format("the checkpoint has format version {}; this femdem reads version {}", c.header.version,
                                 CheckpointHeader::current_version),
                     "restore it with the femdem version that wrote it, or rerun the scene");
  std::uint64_t size = 0, hash = 0;
  r(c.header.dimension, c.header.policies, c.header.labels, c.header.step, c.header.time, size, hash);
  if (size != r.remaining())
    r.fail(size > r.remaining() ? fmt::format("it is truncated: {} of its {} bytes of state are there", r.remaining(), size)
                                : fmt::format("{} bytes follow its {} bytes of state", r.remaining() - size, size));
  c.payload = bytes.substr(bytes.size() - std::size_t(size));
  if (detail::fnv1a(c.payload) != hash) r.fail("its state does not match its checksum (a changed or damaged byte)");
  return c;
}

/// The readable name of a type ("femdem::MohrCoulombSoftening"), for the header's policies.
template <class T>
constexpr std::string_view type_name() {
  std::string_view p = __PRETTY_FUNCTION__;  // "... [with T = NAME; ...]" (g++), "... [T = NAME]" (clang)
  const auto start = p.find("T = ");
  if (start == std::string_view::npos) return p;
  p.remove_prefix(start + 4);
  const auto end = p.find_first_of(";]");
  return p.substr(0, end);
}

}  // namespace femdem
