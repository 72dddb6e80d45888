#pragma once
// One move-only owner for the C handles of the libraries wetcd uses (HDF5 hid_t, PETSc Mat, Vec,
// KSP): the destructor releases the handle, a move leaves the source empty, copies do not exist.
// A library plugs in through a small traits struct:
//   struct Traits {
//     using handle_type = ...;                    // hid_t, Mat, ...
//     static constexpr handle_type empty = ...;   // H5I_INVALID_HID, nullptr
//     static bool valid(handle_type h);           // false for empty
//     static bool release(handle_type h);         // H5Fclose, MatDestroy, ...; true on success
//   };
#include <utility>

namespace wetcd {

template <class Traits>
class UniqueHandle {
 public:
  using handle_type = typename Traits::handle_type;

  UniqueHandle() = default;
  explicit UniqueHandle(handle_type h) : handle_(h) {}
  ~UniqueHandle() { reset(); }
  UniqueHandle(const UniqueHandle&) = delete;
  UniqueHandle& operator=(const UniqueHandle&) = delete;
  UniqueHandle(UniqueHandle&& other) noexcept : handle_(std::exchange(other.handle_, Traits::empty)) {}
  UniqueHandle& operator=(UniqueHandle&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, Traits::empty);
    }
    return *this;
  }

  handle_type get() const { return handle_; }
  bool valid() const { return Traits::valid(handle_); }
  explicit operator bool() const { return valid(); }
  // Releases now and reports whether that succeeded (a destructor cannot report).
  bool close() { return !valid() || Traits::release(std::exchange(handle_, Traits::empty)); }
  void reset() {
    if (valid()) Traits::release(std::exchange(handle_, Traits::empty));
  }
  // Gives the handle up without releasing it (a handle whose release would fail or crash).
  handle_type abandon() { return std::exchange(handle_, Traits::empty); }
  // For the create calls that write the handle through a pointer (MatCreate(comm, h.out())):
  // what was held is released first.
  handle_type* out() {
    reset();
    return &handle_;
  }

 private:
  handle_type handle_ = Traits::empty;
};

}  // namespace wetcd
