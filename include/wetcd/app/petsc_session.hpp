#pragma once
// Scoped MPI + PETSc initialisation: PETSc starts MPI and receives the single-dash options
// of the command line; both are finalised when the session goes out of scope.
#include <string>
#include <vector>

namespace wetcd {

class PetscSession {
 public:
  PetscSession(const std::string& program, const std::vector<std::string>& petsc_options);
  ~PetscSession();
  PetscSession(const PetscSession&) = delete;
  PetscSession& operator=(const PetscSession&) = delete;

 private:
  std::vector<std::string> storage_;
  std::vector<char*> argv_;
};

}  // namespace wetcd
