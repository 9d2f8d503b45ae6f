#pragma once
// Penalty contact between FDEM blocks whose faces are free (never bonded, or bonded by
// interface elements that have failed), after the node-to-surface scheme of the paper
// (Section 3.2; Abaqus' penalty contact): every surface node of a block is a slave, every
// surface triangle of another block a master, and the roles are taken both ways, so each pair
// of touching blocks is searched from both sides. A slave behind a master face by a gap g
// (within the contact thickness) feels k_n A_s g along the face's outward normal, k_n a
// stiffness per unit area and A_s the slave's share (a third) of its block's exposed faces,
// projected on the master face (faces turned away from it count nothing), so that neither the
// coincident corner nodes of bonded blocks nor a block's side faces multiply the stiffness; the reaction goes
// to the face's three nodes by the barycentric weights of the contact point. Friction is
// rate-independent and dissipative after Walton & Braun (J. Rheol. 30 (1986) 949): loading
// along k_n, unloading and reloading along k_n / e^2 from the deepest gap of the contact, so an
// impact keeps a fraction e^2 of its normal energy (e the coefficient of restitution; e = 1 is
// elastic). Friction is
// Coulomb with a penalty stick spring (k_t = k_n): the trial tangential force of the step is
// the last one minus k_t times the slip increment; beyond mu |F_n| it slides at mu |F_n|
// (Wriggers, Computational Contact Mechanics, Sec. 5.2).
// Determinism (DESIGN.md §4): the broad phase is a uniform grid filled by counting sort in face
// order; each slave keeps the nearest admissible face (ties to the lower face index); forces are
// written per slave and gathered per node through a CSR built in slave order.
#include <array>
#include <vector>

#include "core/state_archive.hpp"
#include "core/state_archive.hpp"
#include "core/types.hpp"
#include "geometry/block_mesh.hpp"
#include "geometry/box_bins.hpp"

namespace sphfdem {

struct BlockContactParams {
  double normal_stiffness = 0.0;  // k_n per unit area [Pa/m]; see FdemSystem for the default
  double friction = 0.0;          // mu [1]
  double thickness = 0.0;         // largest gap still treated as contact [m]
  double restitution = 1.0;       // e, in (0, 1] [1]
  double unloading_stiffness() const { return normal_stiffness / (restitution * restitution); }
};

class BlockContact {
 public:
  BlockContact(const BlockMesh& mesh, const BlockContactParams& p);

  // Adds contact forces to f (3 per node) at current positions x (3 per node), given the
  // positions at the last commit (for the slip increment), from the committed friction history;
  // the history they imply is kept as a trial.
  void add_forces(const double* x, const double* x_prev, double* f);
  // The last add_forces' trial history (stick springs, deepest gaps) becomes the committed one.
  void commit_history();
  // Interface element e has failed: its two faces become contact surfaces, and its nodes
  // lose one bond to the block across. A node with no bond left to a block can touch that
  // block's faces. Intact interface faces are no contact surface at all, so a bonded structure
  // pays only for its outer surface.
  void release_interface(std::size_t e);

  long active_contacts() const { return active_; }
  // Contact can happen only between separate bonded assemblies or after a failure; until then
  // the pass is skipped.
  bool needed() const { return assemblies_ > 1 || released_ > 0; }
  // Energy held in the contact springs at the last call: normal (Walton-Braun branch) and
  // tangential stick springs [J].
  double stored_energy() const;
  double max_penetration() const { return max_gap_; }
  const BlockContactParams& params() const { return p_; }
  const std::vector<int>& slaves() const { return slaves_; }
  // Largest k/m over surface nodes, counting every face a node is on as exposed, times 4 (the
  // node as slave and as master, against a partner as light) [1/s^2]: contact's share of
  // omega_max^2 for the stable step.
  double max_stiffness_over_mass(const std::vector<double>& node_mass) const;
  void reset();
  // Checkpoints: this step's records and the friction history (committed and trial). The
  // faces and bonds freed by failed interfaces are not saved: the owner replays
  // release_interface for every removed interface (it commutes), then calls restore_state.
  void save_state(StateArchive& archive, const std::string& prefix) const;
  void restore_state(const StateArchive& archive, const std::string& prefix);

 private:
  struct Face {
    std::array<int, 3> node;
    int block;
    bool active;  // outer faces always; interface faces once their element has failed
  };
  struct Record {  // one slave's contact this step
    int face = -1;
    double w[3] = {0, 0, 0};
    Vec3 force = Vec3::Zero();  // on the slave
    double gap = 0.0;
    double stiffness = 0.0;  // k_n A_s of this contact [N/m]
  };
  void build_grid(const double* x);
  bool bonded(int node, int block) const;

  const BlockMesh& mesh_;
  BlockContactParams p_;
  std::vector<Face> faces_;
  std::vector<int> slaves_;
  std::vector<int> node_slave_;  // node -> slave index or -1
  std::vector<int> active_faces_of_node_;  // a slave is searched only while this is > 0
  std::vector<double> face_area_;
  std::vector<int> node_face_offset_, node_face_;  // node -> its faces (CSR, ascending)
  // a third of the node's active faces' area, projected on a plane of normal n [m^2]
  double slave_area(int node, const Vec3& n, const double* x) const;
  std::size_t outer_count_ = 0;
  // grid
  double cell_ = 0.0;  // smallest cell edge of the broad phase [m]
  BoxBins bins_;
  // per slave: this step's record and the friction history, committed and trial
  struct History {
    Vec3 tangential = Vec3::Zero();  // the stick spring's force [N]
    int last_face = -1;              // the face of the last contact, or -1
    double deepest = 0.0;            // deepest gap of the current contact [m]
  };
  std::vector<Record> records_;
  std::vector<History> history_, trial_;
  bool pending_ = false;  // add_forces wrote a trial since the last commit
  // bonds: node -> (partner block, intact interface elements) pairs
  std::vector<std::vector<std::pair<int, int>>> bonds_;
  long active_ = 0;
  int assemblies_ = 0;
  long released_ = 0;
  double max_gap_ = 0.0;
};

}  // namespace sphfdem
