// ProcessGroup without MPI: one process (PKMLAB_WITH_MPI off).
#include <cstdlib>

#include "core/errors.hpp"
#include "solvers/process_group.hpp"

namespace pkmlab {

ProcessGroup::ProcessGroup() = default;
ProcessGroup::~ProcessGroup() = default;
bool ProcessGroup::built_with_mpi() { return false; }

void ProcessGroup::send(int, const std::string&) const {
  throw Error("ProcessGroup::send: one process only (built without MPI)");
}
std::string ProcessGroup::receive(int) const {
  throw Error("ProcessGroup::receive: one process only (built without MPI)");
}
void ProcessGroup::barrier() const {}
void ProcessGroup::broadcast(std::string&) const {}
void ProcessGroup::broadcast(std::int64_t&) const {}
void ProcessGroup::broadcast(double&) const {}
double ProcessGroup::sum(double value) const { return value; }
void ProcessGroup::abort(int code) const { std::exit(code); }

}  // namespace pkmlab
