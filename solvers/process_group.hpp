// The processes of one run: the MPI ranks when pkmlab is built with MPI (PKMLAB_WITH_MPI) and
// started by a launcher (mpirun, mpiexec, srun), otherwise this process alone. Everything MPI is
// behind this interface (process_group_mpi.cpp / process_group_serial.cpp), so the rest of the
// code builds and runs without MPI.
#pragma once

#include <cstdint>
#include <string>

namespace pkmlab {

class ProcessGroup {
 public:
  // Initialises MPI (MPI_Init_thread, funneled: only the thread that created the group calls MPI)
  // when built with MPI and a launcher's environment is present (OMPI_COMM_WORLD_SIZE, PMI_SIZE,
  // PMIX_RANK); a plain `pkmlab ...` runs as one process without touching MPI. The destructor
  // finalises what this object initialised. At most one per process.
  ProcessGroup();
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  bool uses_mpi() const { return mpi_; }
  static bool built_with_mpi();

  // Point-to-point text messages (one tag; MPI keeps their order between two ranks).
  void send(int dest, const std::string& message) const;
  std::string receive(int source) const;
  // Waits for every rank (sleeping between polls, so that a waiting rank leaves its cores to
  // the others' worker threads).
  void barrier() const;
  // The root's value on every rank.
  void broadcast(std::string& value) const;
  void broadcast(std::int64_t& value) const;
  void broadcast(double& value) const;
  // The sum over the ranks, on every rank.
  double sum(double value) const;
  // Ends every rank (MPI_Abort) or, alone, this process (std::exit).
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

}  // namespace pkmlab
