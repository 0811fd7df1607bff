// ProcessGroup over MPI (PKMLAB_WITH_MPI on). MPI is initialised only under a launcher: a plain
// `pkmlab ...` stays one process and never calls MPI (no singleton start-up cost).
#include <mpi.h>

#include <chrono>
#include <climits>
#include <cstdlib>
#include <string>
#include <thread>

#include "core/errors.hpp"
#include "solvers/process_group.hpp"

namespace pkmlab {

namespace {

constexpr int kTag = 5;

bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(var) != nullptr) return true;
  return false;
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char msg[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, msg, &len);
    throw Error(std::string("MPI: ") + what + " failed: " + std::string(msg, len));
  }
}

}  // namespace

bool ProcessGroup::built_with_mpi() { return true; }

ProcessGroup::ProcessGroup() {
  if (!launched_by_mpi()) return;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) throw Error("ProcessGroup: MPI is already initialised (one group per process)");
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw Error("MPI: the library does not provide MPI_THREAD_FUNNELED");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  mpi_ = true;
}

ProcessGroup::~ProcessGroup() {
  if (mpi_) MPI_Finalize();
}

void ProcessGroup::send(int dest, const std::string& message) const {
  if (!mpi_) throw Error("ProcessGroup::send: not running under MPI");
  if (message.size() > static_cast<std::size_t>(INT_MAX))
    throw Error("ProcessGroup::send: message too long");
  check(MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, dest, kTag,
                 MPI_COMM_WORLD),
        "MPI_Send");
}

// Waiting polls and sleeps instead of MPI's busy wait: a rank's main thread waits for messages
// while its worker threads compute on the same cores.
constexpr auto kPoll = std::chrono::microseconds(100);

std::string ProcessGroup::receive(int source) const {
  if (!mpi_) throw Error("ProcessGroup::receive: not running under MPI");
  MPI_Status status;
  for (int flag = 0;;) {
    check(MPI_Iprobe(source, kTag, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
    if (flag) break;
    std::this_thread::sleep_for(kPoll);
  }
  int count = 0;
  check(MPI_Get_count(&status, MPI_CHAR, &count), "MPI_Get_count");
  std::string out(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(out.data(), count, MPI_CHAR, source, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  return out;
}

void ProcessGroup::barrier() const {
  if (!mpi_) return;
  MPI_Request req;
  check(MPI_Ibarrier(MPI_COMM_WORLD, &req), "MPI_Ibarrier");
  for (int flag = 0;;) {
    check(MPI_Test(&req, &flag, MPI_STATUS_IGNORE), "MPI_Test");
    if (flag) return;
    std::this_thread::sleep_for(kPoll);
  }
}

void ProcessGroup::broadcast(std::string& value) const {
  if (!mpi_) return;
  std::int64_t n = static_cast<std::int64_t>(value.size());
  broadcast(n);
  value.resize(static_cast<std::size_t>(n));
  if (n > INT_MAX) throw Error("ProcessGroup::broadcast: text too long");
  check(MPI_Bcast(value.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

void ProcessGroup::broadcast(std::int64_t& value) const {
  if (!mpi_) return;
  check(MPI_Bcast(&value, 1, MPI_INT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

void ProcessGroup::broadcast(double& value) const {
  if (!mpi_) return;
  check(MPI_Bcast(&value, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

double ProcessGroup::sum(double value) const {
  if (!mpi_) return value;
  double out = 0;
  check(MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}

void ProcessGroup::abort(int code) const {
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace pkmlab
