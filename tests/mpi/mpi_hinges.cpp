// MPI hinge test: the 16-voussoir synthetic arch of tests/unit/test_hinges.cpp with two joints opened
// by rigid rotations (joint 5 by 20 mm at the intrados, beyond the 8 mm detection reach, so
// re-detection drops its open-side contacts; joint 11 by 1 mm at the extrados), decomposed on any
// number of ranks. LoadingMonitor::hinges_now (face records gathered from all ranks) and
// hinges_at_peak after a checkpoint round trip of the snapshot must equal the serial find_hinges
// bit for bit on every rank: the same two hinges at np 1, 2 and 3.
#include <cmath>
#include <cstdio>
#include <string>

#include "archdem/contact_detection.hpp"
#include "archdem/hinges.hpp"
#include "archdem/kernels.hpp"
#include "archdem/synthetic.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/loading_monitor.hpp"
#include "parallel/mpi_communicator.hpp"

using namespace archdem;

namespace {

constexpr int kVoussoirs = 16;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRi = 1.8, kRe = 2.2, kT = kRe - kRi, kDelta = 0.02;

// Rotates the blocks beyond joint j (voussoirs j.. and the right springing) by theta about the point
// at radius r on joint j's current line (through the current positions of voussoir j's face corners).
void open_joint(Model& m, int j, double r, double theta) {
  auto corner = [&](double rr) {
    const double a = kPi * j / kVoussoirs, x0 = rr * std::cos(a), y0 = rr * std::sin(a);
    Index best = -1;
    double dbest = 1e30;
    for (std::size_t i = 0; i < m.gp.size(); ++i) {
      const double d = std::hypot(m.gp.x0[i] - x0, m.gp.y0[i] - y0);
      if (m.gp.block[i] == j && d < dbest) { dbest = d; best = static_cast<Index>(i); }
    }
    return std::array<double, 2>{m.gp.x[best], m.gp.y[best]};
  };
  const auto pi = corner(kRi), pe = corner(kRe);
  const double s = (r - kRi) / kT, px = pi[0] + s * (pe[0] - pi[0]), py = pi[1] + s * (pe[1] - pi[1]);
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    const Index b = m.gp.block[i];
    if (!((m.blocks.kind[b] == BlockKind::Voussoir && b >= j) || b == kVoussoirs + 1)) continue;
    const double dx = m.gp.x[i] - px, dy = m.gp.y[i] - py;
    m.gp.x[i] = px + std::cos(theta) * dx - std::sin(theta) * dy;
    m.gp.y[i] = py + std::sin(theta) * dx + std::cos(theta) * dy;
    m.gp.ux[i] = m.gp.x[i] - m.gp.x0[i];
    m.gp.uy[i] = m.gp.y[i] - m.gp.y0[i];
  }
}

bool same(const std::vector<Hinge>& a, const std::vector<Hinge>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].joint != b[k].joint || a[k].face != b[k].face || a[k].x != b[k].x || a[k].y != b[k].y ||
        a[k].opening != b[k].opening || a[k].open_fraction != b[k].open_fraction)
      return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession session(&argc, &argv);
  MpiCommunicator comm;
  int failures = 0;
  auto check = [&](bool ok, const std::string& what) {
    const bool bad = comm.any(!ok);
    if (comm.rank() == 0) std::printf("%s %s\n", bad ? "FAIL" : "ok  ", what.c_str());
    if (bad) ++failures;
  };
  try {
    CaseSpec c;
    Model& m = c.model;
    m.rounding = 0.004;
    add_masonry_materials(m);
    add_semicircular_arch(m, kRi, kRe, kVoussoirs, 0, /*fix_springings=*/false);
    detect_contacts(m, true);
    open_joint(m, 5, kRe - kDelta, -20e-3 / (kT - kDelta));
    open_joint(m, 11, kRi + kDelta, 1e-3 / (kT - kDelta));
    detect_contacts(m, false);
    update_contact_geometry(m);
    contact_forces(m, 1e-6, {});
    const auto serial = find_hinges(m);
    std::string list;
    for (const Hinge& h : serial) list += " " + std::to_string(h.joint) + h.face.substr(0, 1);
    check(serial.size() == 2 && serial[0].joint == 5 && serial[0].face == "extrados" && serial[1].joint == 11 &&
              serial[1].face == "intrados",
          "serial hinges 5e 11i:" + list);

    Decomposition d(c, comm, nullptr, {}, &m.contacts);
    LoadingMonitor monitor(d, comm);
    check(same(monitor.hinges_now(), serial), "hinges_now on " + std::to_string(comm.size()) + " rank(s) = serial");
    // The peak snapshot as a checkpoint carries it: header, tag, the face records of all ranks.
    const auto mine = pack_joint_faces(d.local().model, ring_joints(d.global().model), d.reported_gridpoints(),
                                       d.reported_contacts());
    const auto all = comm.allgatherv(std::span<const double>(mine));
    // The faces must really be split: on more than one rank, more than one rank sends face positions.
    std::int64_t senders = mine.empty() ? 0 : 1;
    comm.sum(std::span<std::int64_t>(&senders, 1));
    check(comm.size() == 1 || senders > 1, "face records from " + std::to_string(senders) + " rank(s)");
    std::vector<double> v = monitor.save();
    check(v.size() == 6 && v[5] == -static_cast<double>(kFaceRecordSize), "empty snapshot saved with its tag");
    v.insert(v.end(), all.begin(), all.end());
    LoadingMonitor restored(d, comm);
    restored.restore(v);
    check(same(restored.hinges_at_peak(), serial), "hinges_at_peak after restore = serial");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: %s\n", comm.rank(), e.what());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
