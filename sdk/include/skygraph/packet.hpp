// Packets: typed, immutable, shared by reference count between nodes.
//
// Port type identity is a name hash, not RTTI: `typeid` is not reliable across
// shared libraries loaded with RTLD_LOCAL, a name is.
//
//   struct Blob { cv::Point2d c; };
//   SKYGRAPH_PACKET_TYPE(Blob, "acme.Blob");     // once, at global scope
//   auto p = skygraph::Packet::make(Blob{{1, 2}});
//   if (const Blob* b = p.get<Blob>()) ...
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <type_traits>
#include <utility>

namespace skygraph {

constexpr std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

struct TypeId {
  std::uint64_t hash = 0;
  std::string_view name;
  friend constexpr bool operator==(TypeId a, TypeId b) { return a.hash == b.hash; }
};

// Specialised by SKYGRAPH_PACKET_TYPE; an unregistered type fails to compile here.
template <class T>
struct PacketType;

template <class T>
constexpr TypeId type_id() {
  return {fnv1a(PacketType<T>::name), PacketType<T>::name};
}

// A packet owns its value through shared_ptr<const void>: copying a Packet is a
// reference-count increment, never a copy of the value (or of a frame's pixels).
class Packet {
 public:
  Packet() = default;

  template <class T>
  static Packet make(T&& value) {
    using V = std::decay_t<T>;
    return Packet(std::make_shared<const V>(std::forward<T>(value)), type_id<V>());
  }

  bool empty() const noexcept { return !data_; }
  explicit operator bool() const noexcept { return bool(data_); }
  TypeId type() const noexcept { return type_; }

  // nullptr when empty or of another type.
  template <class T>
  const T* get() const noexcept {
    return (data_ && type_ == type_id<T>()) ? static_cast<const T*>(data_.get()) : nullptr;
  }

  void reset() noexcept { data_.reset(); }

  // When the source emitted the data this packet derives from (steady clock, ns; 0: unknown).
  // Stamped by the executor: a node's outputs carry the oldest origin among its inputs, so a
  // sink's "now - origin" is its end-to-end latency (frame in -> command out).
  std::int64_t origin_ns() const noexcept { return origin_ns_; }
  void set_origin_ns(std::int64_t t) noexcept { origin_ns_ = t; }

 private:
  Packet(std::shared_ptr<const void> d, TypeId t) : data_(std::move(d)), type_(t) {}
  std::shared_ptr<const void> data_;
  TypeId type_{};
  std::int64_t origin_ns_ = 0;
};

}  // namespace skygraph

#define SKYGRAPH_PACKET_TYPE(T, NAME)                  \
  template <>                                          \
  struct skygraph::PacketType<T> {                     \
    static constexpr std::string_view name = NAME;     \
  }
