#pragma once
// MPI wiring for campaigns: initialised only when launched by mpirun (OpenMPI's environment), so the
// plain executable never starts an MPI runtime. Without MPI at build time this is a one-rank stub.
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>
#ifdef CRUSHLAB_WITH_MPI
#include <mpi.h>
#endif

namespace crushlab::cli {

class Mpi {
 public:
  Mpi(int* argc, char*** argv) {
#ifdef CRUSHLAB_WITH_MPI
    if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMI_SIZE") == nullptr) return;
    MPI_Init(argc, argv);
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
    (void)argc;
    (void)argv;
#endif
  }
  ~Mpi() {
#ifdef CRUSHLAB_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  Mpi(const Mpi&) = delete;
  Mpi& operator=(const Mpi&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

  // Gathers (index, text) records of every rank on rank 0 (all = true: on every rank).
  std::vector<std::pair<int, std::string>> gather(const std::vector<std::pair<int, std::string>>& local, bool all = false) const {
#ifdef CRUSHLAB_WITH_MPI
    std::string blob;
    for (const auto& [i, s] : local) blob += std::to_string(i) + ' ' + std::to_string(s.size()) + ' ' + s;
    int len = static_cast<int>(blob.size());
    std::vector<int> lens(size_), displs(size_);
    if (all)
      MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, MPI_COMM_WORLD);
    else
      MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string text;
    if (rank_ == 0 || all) {
      int total = 0;
      for (int r = 0; r < size_; ++r) {
        displs[r] = total;
        total += lens[r];
      }
      text.resize(total);
    }
    if (all)
      MPI_Allgatherv(blob.data(), len, MPI_CHAR, text.data(), lens.data(), displs.data(), MPI_CHAR, MPI_COMM_WORLD);
    else
      MPI_Gatherv(blob.data(), len, MPI_CHAR, text.data(), lens.data(), displs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    std::vector<std::pair<int, std::string>> out;
    size_t p = 0;
    while ((rank_ == 0 || all) && p < text.size()) {
      const size_t a = text.find(' ', p), b = text.find(' ', a + 1);
      const int idx = std::stoi(text.substr(p, a - p));
      const size_t n = std::stoul(text.substr(a + 1, b - a - 1));
      out.emplace_back(idx, text.substr(b + 1, n));
      p = b + 1 + n;
    }
    return out;
#else
    (void)all;
    return local;
#endif
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace crushlab::cli
