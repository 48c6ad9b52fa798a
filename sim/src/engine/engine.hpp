#pragma once
// The engine behind Simulation (crushlab/sim/engine/simulation.hpp): its state and the member
// functions by job — simulation.cpp (construction, energies), rebuild.cpp (neighbour rebuilds),
// integrator.cpp (the step), pair_forces.cpp, bonds.cpp, partition.cpp, probes.cpp and
// ../wall/wall_contacts.cpp. Private to sim/src: the public header shows only what a caller uses.
#include <cstdint>
#include <memory>
#include <vector>

#include "crushlab/sim/bond/bond_set.hpp"
#include "crushlab/sim/contact/contact_registry.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/wall/mesh.hpp"
#include "kick_vector.hpp"

namespace crushlab::sim {

class Engine {
 public:
  Engine(const Scenario& s, double dt, int threads);

  void step() { run_steps(1); }
  void run_steps(long n);  // one OpenMP team for all n steps
  // One step of another length (landing exactly on a camera time); use it on a copy, so the run's
  // own trajectory keeps its fixed step.
  void step_with(double dt) {
    const double keep = dt_;
    dt_ = dt;
    run_steps(1);
    dt_ = keep;
  }

  double time_s() const { return t_; }
  double dt() const { return dt_; }
  long steps() const { return steps_; }
  int threads() const { return threads_; }
  long neighbor_rebuilds() const { return rebuilds_; }         // of the sphere pair list
  long mesh_rebuilds() const { return mesh_rebuilds_; }         // of the mesh walls' candidate triangles
  const State& state() const { return st_; }          // in storage order; state().id maps to the scenario
  int slot_of(int sphere) const { return slot_of_[sphere]; }  // storage slot of scenario sphere
  void set_fixed_velocity(int sphere, const Eigen::Vector3d& v_m_s);  // simulation_api.cpp
  Energies energies() const;
  const std::vector<ProbeRecord>& probes() const { return probes_; }
  // Unbonded overlaps found at t = 0 (a scenario that refuses them never gets this far).
  const InitialOverlaps& initial_overlaps() const { return initial_overlaps_; }
  size_t pair_count() const { return pairs_.size(); }
  long active_contacts() const;
  // Bonds, indexed as in Scenario::bonds.
  size_t bond_count() const { return bonds_.size(); }
  bool bond_intact(size_t b) const { return bonds_.intact[bonds_.slot[b]] != 0; }
  // Forces and moments act on the bond's sphere with the lower storage slot (slot_of), which is
  // Scenario::bonds[b].a or .b; negate them for the other one.
  const BondForceState& bond_state(size_t b) const { return bonds_.state[bonds_.slot[b]]; }
  long bonds_broken() const;
  std::vector<BondBreak> bond_breaks() const;  // in order of time, then bond index
  double skin_m() const { return skin_; }
  // Force the particles exert on wall w now (N; the reaction of its contacts, summed in storage
  // order), and the wall's displacement from its position in the scenario (m).
  Eigen::Vector3d wall_force_n(int w) const;
  Eigen::Vector3d wall_offset_m(int w) const { return {woff_[3 * w], woff_[3 * w + 1], woff_[3 * w + 2]}; }
  // Contact loading energy of a scenario sphere with the walls (J): the Hertz strain energy its wall
  // contacts took up while loading, summed over the run (the comminution effect's input).
  double wall_loading_energy_j(int sphere) const { return wall_work_[slot_of_[sphere]]; }

 private:
  static constexpr int kMaxWallContacts = 8;  // per particle
  static constexpr int kSerialBelow = 512;     // fewer particles: one thread

  // Neighbour rebuilds (engine/rebuild.cpp): the pair list and/or the mesh candidates, then the partition.
  void rebuild(bool pairs, bool mesh);
  void rebuild_pairs();
  void rebuild_mesh_candidates();
  void init_external_loads();
  void init_bonds();  // engine/bonds.cpp
  void compute_forces();  // outside a team: initial forces
  void pair_forces();
  void bond_forces();
  void particle_forces(bool then_kick);  // gather + walls + gravity (+ second half kick)
  // v_end, w_end: particle i's velocity and spin estimated at the end of the step (contact_law.hpp).
  int wall_contacts(int i, int slot0, const double v_end[3], const double w_end[3]);
  void kick_particle(int i, double half_dt);
  void finish_rolling(int i);    // the rolling torque's direction (after the gather)
  ParticleArrays arrays();       // State's arrays for the vector loops (kick_vector.hpp)
  bool vector_loops_ = true;     // kick_drift and the finish on vectors (false: the scalar code, the same bits)
  // The threads' blocks for a team of `team` (engine/partition.cpp): particles part_[t] .. part_[t+1],
  // their pairs, and per bond law group g its bonds bond_part_[g (team + 1) + t] .. [... + t + 1].
  void partition(int team);
  int team_ = 0;  // the team size of the current partition
  std::vector<int> part_, bond_part_;
  // Per thread, on cache lines of its own (no false sharing): what its kick_drift saw of the
  // displacements (the skin tests of rebuild.cpp) and its measured work time since the last partition.
  struct alignas(128) ThreadSlot {
    double pair_lo[3], pair_hi[3];  // bounding box of the displacements since the pair list was built (m)
    double pair_max2, mesh_max2;    // largest displacement^2 since the pair list / the mesh candidates (m^2)
    double busy_s;
  };
  std::vector<ThreadSlot> slots_;
  // Load feedback: each block's modelled cost at the last partition, each particle's learned cost scale.
  std::vector<double> block_cost_, pscale_;
  void kick_drift();
  void step_in_team();
  void init_probes();
  void move_walls();  // wall offsets and velocities at t_, and how far they moved since the rebuild
  void check_initial_overlaps();  // after the t = 0 forces
  void update_probes();
  double probe_overlap(const ProbeRecord& p) const;
  const ContactCoefficients& coeff(int ma, int mb) const { return coeffs_[ma * nmat_ + mb]; }

  const Scenario sc_;  // own copy: a Simulation outlives the caller's scenario safely
  double dt_, t_ = 0.0, skin_ = 0.0;
  long steps_ = 0, rebuilds_ = 0, mesh_rebuilds_ = 0;
  int threads_ = 1;
  int nmat_ = 0;
  Eigen::Vector3d g_;
  const ContactLawEntry* contact_law_ = nullptr;  // the scenario's contact law (contact/contact_registry.hpp)
  std::vector<ContactCoefficients> coeffs_;
  State st_;
  std::vector<int> slot_of_;  // scenario sphere -> storage slot
  std::vector<double> ref_x_, ref_y_, ref_z_;     // positions when the pair list was built
  std::vector<double> mref_x_, mref_y_, mref_z_;  // ... when the mesh candidates were found

  // Sphere-sphere pairs (half list) with history and per-step results.
  PairBuilder builder_;
  PairTopology pairs_, fresh_;
  std::vector<double> nhx_, nhy_, nhz_;
  std::vector<std::uint8_t> nact_;
  bool has_mesh_ = false;
  std::vector<double> hx_, hy_, hz_;                 // per-contact history of the law (Hertz-Mindlin: spring force, N)
  std::vector<PairOut> pout_;
  std::vector<EndVelocity> vend_;                    // per slot, set by kick_drift
  std::vector<std::uint8_t> pactive_;

  // Wall contacts: kMaxWallContacts slots per particle, current and previous (for history).
  struct WallSlots {
    std::vector<int> count, wall;
    std::vector<double> nx, ny, nz, hx, hy, hz, overlap, fn, ftx, fty, ftz, energy;  // ft*: tangential force on the particle (N)
    void resize(size_t n);
  };
  WallSlots cur_, prev_;
  std::vector<double> wall_work_, wall_energy_prev_;  // per slot: loading energy (J), last step's wall strain energy (J)
  std::vector<MeshGrid> mesh_grids_;                 // per wall (empty for planes)
  bool moving_walls_ = false;
  std::vector<double> woff_, wvel_, wref_;           // per wall (3 each): offset and velocity at t_, offset at the last rebuild
  double wall_shift_ = 0.0;                          // largest wall displacement since the last rebuild (m)
  std::vector<int> cand_offsets_, cand_wall_, cand_tri_;  // mesh candidates per particle (CSR)
  std::vector<int> cand_count_;
  std::vector<std::vector<int>> cand_wall_blocks_, cand_tri_blocks_;

  BondSet bonds_;  // bonds by law, their state, results and breaks (bond/bond_set.hpp)
  // External forces (N) with their ramp times, per slot.
  bool has_external_ = false;
  std::vector<double> ext_x_, ext_y_, ext_z_, ext_ramp_;

  std::vector<ProbeRecord> probes_;
  InitialOverlaps initial_overlaps_;
};

}  // namespace crushlab::sim
