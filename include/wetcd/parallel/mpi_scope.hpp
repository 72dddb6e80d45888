#pragma once
// MPI initialised for the scope of one object, for commands that need MPI without PETSc (`wetcd
// check` reads the bridge table with HDF5, which needs MPI). Does nothing where MPI is running
// already; finalises only what it initialised, however the scope ends.
namespace wetcd::parallel {

class MpiScope {
 public:
  MpiScope();
  ~MpiScope();
  MpiScope(const MpiScope&) = delete;
  MpiScope& operator=(const MpiScope&) = delete;

 private:
  bool mine_ = false;
};

}  // namespace wetcd::parallel
