// HDF5 handle that closes itself (private to the snapshot reader and writer).
#pragma once
#include <hdf5.h>

namespace gfdmix {

// Closes an HDF5 handle on scope exit, so the early returns of PetscCheck leak nothing.
class H5Id {
public:
  H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  H5Id(const H5Id &)            = delete;
  H5Id &operator=(const H5Id &) = delete;
  ~H5Id() { release(); }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  herr_t release()
  {
    const herr_t e = id_ >= 0 ? close_(id_) : 0;
    id_            = -1;
    return e;
  }

private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

} // namespace gfdmix
