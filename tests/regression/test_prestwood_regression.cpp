// Regression: a fast Prestwood variant (tests/regression/prestwood-regression.toml: the default case,
// single Mohr-Coulomb fill block with h = 0.2 m zones, platen at 2.5 mm/s, stop at 25 mm of travel
// or a 20 % load drop) is built with archdem-build and run with archdem-mpi on one rank; its
// summary.json must keep the stored reference behaviour: the peak load within a stated band of the
// reference, the peak passed, and a four-hinge mechanism with one hinge near the platen
// (docs/validation.md, "Regression test").
//
// This is not a validation against the experiment (coarse mesh, 2.5 x the paper's rate); it keeps
// the engine's answer on the real bridge from drifting unnoticed. About 617 000 steps: 5 min at
// 2000 steps/s.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

// Reference: this test's own run on the current engine (serial, Release build, GCC 12; docs/validation.md
// section 3). To regenerate, run the test and copy peak_load_kN and displacement_at_peak_mm of
// BUILD/regression-prestwood/run/summary.json, and the 1-mm-mean peak (smoothed_peak_kN of its
// histories, which the check prints when it fails).
constexpr double kReferencePeakKN = 262.5;    // of the load smoothed over 0.0625 mm of travel (raw 263.4)
constexpr double kReferenceDispAtPeakMM = 15.05;
constexpr double kTravelMM = 25.0;  // max_displacement of the loading stage
// The peak of the load averaged over 1 mm of platen travel (histories every 100 steps): the chatter
// averages out, so this is the robust number; 3 % band (the spike-free top of the curve moves only
// with the physics).
constexpr double kReferenceSmoothedPeakKN = 261.8;
constexpr double kSmoothedTolerance = 0.03;
// Tolerance on the peak: 5 %. The run is deterministic (bitwise the same on one build for any rank
// count), so the band only has to absorb round-off differences between compilers and flags, which
// change the contact chatter near the peak. The load carries that chatter (spikes of up to +3 % over
// the 1-mm mean), and the peak is the top of one such spike, so a different rounding path can move it
// by a few per cent. Anything beyond 5 % is a change of the physics (contact law, zones, damping,
// loading, geometry) and must come with a new reference and a note in docs/validation.md.
// The displacement at the peak sits on a flat top of the curve (257-262 kN, 1-mm means, from 11 to
// 19 mm), so its band is wide (25 %); a rounding change can move it along that top.
constexpr double kPeakTolerance = 0.05;
constexpr double kDispTolerance = 0.25;
// Peak passed: over the last millimetre of travel the load is at least this much below the smoothed
// peak (measured: 242.2 kN, 7.5 % below).
constexpr double kPostPeakDrop = 0.05;
constexpr double kPlatenX = 0.75 * 6.550;  // platen centre, m (description: position 0.75 of the span)
constexpr double kNearPlaten = 0.75;       // m: within 0.75 m (about 1/9 of the span) of the platen centre

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": (-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}

struct HingeOut {
  int joint;
  double x;
  std::string face;
};

std::vector<HingeOut> json_hinges(const std::string& json, const std::string& key) {
  std::vector<HingeOut> out;
  const auto start = json.find("\"" + key + "\": [");
  if (start == std::string::npos) return out;
  const auto end = json.find(']', start);
  const std::string list = json.substr(start, end - start);
  const std::regex re(R"re(\{"joint": (-?[0-9]+), "x_m": (-?[0-9.eE+-]+), "y_m": [^,]+, "face": "([a-z]+)")re");
  for (std::sregex_iterator it(list.begin(), list.end(), re), e; it != e; ++it)
    out.push_back({std::stoi((*it)[1]), std::stod((*it)[2]), (*it)[3]});
  return out;
}

std::vector<double> read_history(const std::string& file, const std::string& name) {
  std::vector<double> v;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return v;
  const hid_t d = H5Dopen2(f, ("/histories/" + name).c_str(), H5P_DEFAULT);
  if (d >= 0) {
    const hid_t sp = H5Dget_space(d);
    v.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
    if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) v.clear();
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Fclose(f);
  return v;
}

// Largest mean of the load over `window` m of platen travel among the records from index `first` on
// (the loading stage), kN.
double smoothed_peak_kN(const std::vector<double>& load, const std::vector<double>& uy, std::size_t first,
                        double window) {
  double best = 0, sum = 0;
  std::size_t lo = first;
  for (std::size_t hi = first; hi < load.size(); ++hi) {
    sum += load[hi];
    while (uy[lo] - uy[hi] > window) sum -= load[lo++];
    if (uy[first] - uy[hi] >= window) best = std::max(best, sum / static_cast<double>(hi - lo + 1));
  }
  return best * 1e-3;
}

// Largest load sample past `travel` m of platen travel in the loading stage, kN (past the start-up
// transient of the prescribed velocity: what the impulse checks compare with the 1-mm-mean peak).
double largest_load_past_kN(const std::vector<double>& load, const std::vector<double>& uy, std::size_t first,
                            double travel) {
  double largest = 0;
  for (std::size_t k = first; k < load.size(); ++k)
    if (uy[first] - uy[k] > travel) largest = std::max(largest, load[k] * 1e-3);
  return largest;
}

// An empty folder `name` under the build tree for one test's run.
// The contacts' own energy (spring energy + slip + release - work absorbed, docs/theory.md "Energy")
// over the work supplied by gravity and the platen, from summary.json's budget of a run kept from
// step 0. NaN (every comparison fails) when nothing was supplied.
double contact_energy_share(const std::string& json) {
  const double supplied = json_number(json, "body_work") + json_number(json, "boundary_work");
  EXPECT_GT(supplied, 0.0);
  EXPECT_EQ(json_number(json, "from_step"), 0.0);
  return supplied > 0 ? json_number(json, "contact_generated") / supplied : std::nan("");
}

// Mean load (kN) over the last millimetre of platen travel: whether the peak was passed. NaN when the
// histories are empty past `first`.
double mean_over_last_mm_kN(const std::vector<double>& load, const std::vector<double>& uy, std::size_t first) {
  double sum = 0;
  int n = 0;
  for (std::size_t k = load.size(); k-- > first && uy[k] - uy.back() < 1e-3;) { sum += load[k]; ++n; }
  EXPECT_GT(n, 0);
  return n > 0 ? sum / n * 1e-3 : std::nan("");
}

std::filesystem::path fresh_run_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(ARCHDEM_BINARY_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// One run of a description: built with archdem-build and run with archdem-mpi (one rank) in `dir`;
// its summary and the loading-stage histories (records after the gravity stage's steps).
struct RegressionRun {
  std::string json;
  std::vector<double> load, uy, step;
  std::size_t first = 0;  // first record of the loading stage
};

void run_description(const std::filesystem::path& desc, const std::filesystem::path& dir, RegressionRun& out) {
  namespace fs = std::filesystem;
  const std::string bin = ARCHDEM_BINARY_DIR;
  const std::string build = bin + "/archdem-build " + desc.string() + " -o " + (dir / "case.h5").string() + " > " +
                            (dir / "build.log").string() + " 2>&1";
  ASSERT_EQ(std::system(build.c_str()), 0) << read_file(dir / "build.log");
  const std::string run = bin + "/archdem-mpi " + (dir / "case.h5").string() + " -o " + (dir / "run").string() +
                          " --checkpoint-every 0 > " + (dir / "run.log").string() + " 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0) << read_file(dir / "run.log");
  out.json = read_file(dir / "run" / "summary.json");
  ASSERT_NE(out.json.find("\"status\": \"ok\""), std::string::npos) << out.json;
  const std::string results = (dir / "run" / "results.h5").string();
  out.load = read_history(results, "platen_reaction");
  out.uy = read_history(results, "platen_uy");
  out.step = read_history(results, "step");
  ASSERT_FALSE(out.load.empty());
  ASSERT_EQ(out.load.size(), out.uy.size());
  ASSERT_EQ(out.load.size(), out.step.size());
  const std::regex re("\"name\": \"gravity\", \"steps\": ([0-9]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out.json, m, re)) << out.json;
  const double n = std::stod(m[1]);
  while (out.first < out.step.size() && out.step[out.first] <= n) ++out.first;
}

// run_description of a description given as text (a shipped one edited by the test), written to
// dir/variant.toml.
void run_description_text(const std::string& text, const std::filesystem::path& dir, RegressionRun& out) {
  { std::ofstream(dir / "variant.toml") << text; }
  run_description(dir / "variant.toml", dir, out);
}

}  // namespace

TEST(Prestwood, CoarseCollapseLoadAndMechanism) {
  namespace fs = std::filesystem;
  const fs::path dir = fresh_run_dir("regression-prestwood");
  RegressionRun r;
  run_description(fs::path(ARCHDEM_SOURCE_DIR) / "tests/regression/prestwood-regression.toml", dir, r);
  if (HasFatalFailure()) return;
  const std::string& json = r.json;
  const auto& load = r.load;
  const auto& uy = r.uy;
  const std::size_t first = r.first;

  const double peak = json_number(json, "peak_load_kN");
  const double disp = json_number(json, "displacement_at_peak_mm");
  EXPECT_NEAR(peak, kReferencePeakKN, kPeakTolerance * kReferencePeakKN);
  EXPECT_NEAR(disp, kReferenceDispAtPeakMM, kDispTolerance * kReferenceDispAtPeakMM);
  EXPECT_LT(disp, kTravelMM) << "the peak must lie inside the platen travel";
  // The block model stays far inside the contact geometry's assumption (overlaps below the rounding
  // length d): stiff mortar and ring-fill joints (35 GPa/m). Measured 0.037 d (0.08 mm) over the run;
  // a quarter of d would mean a joint sinking 0.55 mm, 7x that, which only a broken contact law gives.
  EXPECT_LT(json_number(json, "max_overlap_over_rounding"), 0.25);
  // The energy budget (docs/theory.md, "Energy"): the contact model creates no energy of its own. Its
  // budget (spring energy + slip + release - work absorbed) is slightly negative, -15.4 J/m of 1381 J/m
  // supplied (-1.1 %): contacts that close within one step miss part of their spring's work by the
  // trapezoidal rule. 2 % either way: the contact defects the budget has found created 12-240 % on
  // the elastic Voronoi cases (force-free lone corners, corner lengths that jumped at re-detections).
  EXPECT_NEAR(contact_energy_share(json), 0.0, 0.02);
  const double smoothed = smoothed_peak_kN(load, uy, first, 1e-3);
  EXPECT_NEAR(smoothed, kReferenceSmoothedPeakKN, kSmoothedTolerance * kReferenceSmoothedPeakKN);
  // Peak passed: the mean load over the last millimetre of travel.
  EXPECT_LT(mean_over_last_mm_kN(load, uy, first), (1.0 - kPostPeakDrop) * smoothed) << "the load has not fallen after the peak";

  // The mechanism: at the end of the travel four hinges alternating between the faces (measured:
  // 5 e, 18 i, 28 e, 38 i; hinges from the joint geometry, docs/validation.md section 2); at the peak
  // (15.1 mm) the first three of them, the right-springing hinge opening after the peak on this coarse
  // mesh (at h = 0.1 m all four are open at the peak); one hinge under or next to the platen at the peak.
  for (const char* key : {"hinges_at_peak", "hinges"}) {
    const auto mech = json_hinges(json, key);
    std::string list;
    for (const auto& h : mech) list += std::to_string(h.joint) + h.face.substr(0, 1) + "@" + std::to_string(h.x) + " ";
    if (std::string(key) == "hinges") EXPECT_EQ(mech.size(), 4u) << key << ": " << list;
    else EXPECT_GE(mech.size(), 3u) << key << ": " << list;
    // A mechanism alternates faces along the ring: consecutive hinges pivot about opposite faces.
    for (std::size_t k = 1; k < mech.size(); ++k) EXPECT_NE(mech[k].face, mech[k - 1].face) << key << ": " << list;
  }
  bool near = false;
  for (const auto& h : json_hinges(json, "hinges_at_peak")) near = near || std::abs(h.x - kPlatenX) <= kNearPlaten;
  EXPECT_TRUE(near) << "no hinge at the peak within " << kNearPlaten << " m of the platen at x = " << kPlatenX;
}


// Density scaling: the same coarse case with every gridpoint's inertial mass raised so that
// the step is 3.0e-5 s (the real-mass step of this mesh is 1.65e-5 s: most masses scaled by up to
// 3.3x, far more than the Voronoi cases need) must give the same smoothed peak load within 2 %:
// at 2.5 mm/s the inertial forces of the scaled masses (m' a, with the platen's accelerations only at
// contact events) are small against the 250-290 kN carried, and the scaled model reaches the same
// quasi-static states, only with fewer steps (docs/theory.md, "Density scaling").
TEST(Prestwood, DensityScalingKeepsTheCoarsePeakLoad) {
  const std::filesystem::path dir = fresh_run_dir("regression-prestwood-scaled");
  std::string desc = read_file(std::string(ARCHDEM_SOURCE_DIR) + "/tests/regression/prestwood-regression.toml");
  ASSERT_EQ(desc.find("[numerics]"), std::string::npos) << "the description has a [numerics] table already";
  desc += "\n[numerics]\ndensity_scaling = 3.0e-5\n";
  RegressionRun r;
  run_description_text(desc, dir, r);
  if (HasFatalFailure()) return;
  const std::string& json = r.json;
  const auto& load = r.load;
  const auto& uy = r.uy;
  const std::size_t first = r.first;
  // Against the real-mass run's smoothed peak (kReferenceSmoothedPeakKN, which the test above keeps
  // within 3 % of this build's own real-mass run).
  EXPECT_NEAR(smoothed_peak_kN(load, uy, first, 1e-3), kReferenceSmoothedPeakKN, 0.02 * kReferenceSmoothedPeakKN);
  const double steps = json_number(json, "steps");
  EXPECT_LT(steps, 0.7 * 611950) << "scaling to 1.8x the real step must save steps";
}

// A Voronoi fill (tests/regression/prestwood-voronoi-regression.toml: the bridge with elastic Voronoi
// cells of 50 cm, model 3, zones 0.2 m, platen at 2.5 mm/s, stop at 25 mm or a 20 % load drop), one
// rank, about 810 000 steps. It guards the cell-joint contacts and, above all, that the load curve of
// a Voronoi fill carries no impulses: a corner that sinks into a face with no force and meets the whole
// overlap in one step puts a spike on the load (docs/theory-contacts.md section 3). With only 25 cells
// the fill of this variant is the most sensitive to the corner geometry.
// Reference: this test's own run on the current engine (serial, Release, GCC 12): smoothed peak
// 278.6 kN at 16.4 mm, 1-mm-mean peak 277.2 kN, largest sample past 0.1 mm 282.1 kN (1.02x), hinges
// at the end 6 e, 19 i, 28 e, 38 i, 812 140 steps.
// To regenerate, copy peak_load_kN of BUILD/regression-prestwood-voronoi/run/summary.json and the
// 1-mm-mean peak (smoothed_peak_kN of its histories).
constexpr double kVoronoiReferencePeakKN = 278.6;
constexpr double kVoronoiReferenceMeanPeakKN = 277.2;

TEST(Prestwood, VoronoiFillCollapseWithoutImpulses) {
  const std::filesystem::path dir = fresh_run_dir("regression-prestwood-voronoi");
  RegressionRun r;
  run_description(std::string(ARCHDEM_SOURCE_DIR) + "/tests/regression/prestwood-voronoi-regression.toml", dir, r);
  if (HasFatalFailure()) return;
  const std::vector<double>&load = r.load, &uy = r.uy;
  const std::string& json = r.json;
  const std::size_t first = r.first;
  // Bands as for the block case above (deterministic run; the bands absorb compiler round-off through
  // the contact chatter): 5 % on the smoothed peak, 3 % on the 1-mm mean.
  EXPECT_NEAR(json_number(json, "peak_load_kN"), kVoronoiReferencePeakKN, 0.05 * kVoronoiReferencePeakKN);
  const double mean_peak = smoothed_peak_kN(load, uy, first, 1e-3);
  EXPECT_NEAR(mean_peak, kVoronoiReferenceMeanPeakKN, 0.03 * kVoronoiReferenceMeanPeakKN);
  // No impulses: past the first 0.1 mm of travel (the start-up transient of the prescribed velocity),
  // no load sample above 1.15x the 1-mm-mean peak (measured 1.02; the contact defects this guards against
  // gave 1.13-1.27: force-free lone corners, corner lengths that jumped at re-detections, a corner couple).
  const double largest = largest_load_past_kN(load, uy, first, 1e-4);
  EXPECT_LE(largest, 1.15 * mean_peak) << "a load impulse of " << largest << " kN on a " << mean_peak << " kN curve";
  // The contact model creates no energy of its own (docs/theory.md, "Energy"): measured -2.9 % of the
  // work supplied. Negative is the work that contacts closing within one step miss by the trapezoidal
  // rule, more at deeper overlaps (-1.1 % in the block case at 0.04 d, here 2.7 d): down to -5 %.
  // Positive is the contact model creating energy: contact defects gave +16 % on this case and 12-240 %
  // on the elastic Voronoi cases; 2 % is the block case's band.
  const double share = contact_energy_share(json);
  EXPECT_LT(share, 0.02) << "the contacts created " << 100 * share << " % of the work supplied";
  EXPECT_GT(share, -0.05) << "the contacts lost " << -100 * share << " % of the work supplied";
  // Peak passed: the last millimetre at least 5 % below the smoothed peak (measured 252.5 kN, -9 %).
  EXPECT_LT(mean_over_last_mm_kN(load, uy, first), 0.95 * json_number(json, "peak_load_kN"))
      << "the load has not fallen after the peak";
  // Four hinges alternating at the end, one of them under or next to the platen.
  const auto mech = json_hinges(json, "hinges");
  std::string list;
  for (const auto& h : mech) list += std::to_string(h.joint) + h.face.substr(0, 1) + "@" + std::to_string(h.x) + " ";
  EXPECT_EQ(mech.size(), 4u) << list;
  for (std::size_t k = 1; k < mech.size(); ++k) EXPECT_NE(mech[k].face, mech[k - 1].face) << list;
  bool near = false;
  for (const auto& h : mech) near = near || std::abs(h.x - kPlatenX) <= kNearPlaten;
  EXPECT_TRUE(near) << "no hinge within " << kNearPlaten << " m of the platen: " << list;
}

// Density scaling on the Voronoi fill (docs/theory.md, "Density scaling"): the variant above with its inertial masses scaled to a 27 us step (its real-mass step
// is 15.2 us, so most of its gridpoints are scaled, by up to 3.2x) must keep the 1-mm-mean peak of the
// real-mass run within 2 % (the accuracy required of density scaling; measured 274.6 kN, -0.9 %, 460 190 steps)
// and carry no impulse (measured 1.01x): heavier masses carry more kinetic energy out of the fill's
// sudden rearrangements. At 36 us the peak still holds (+0.5 %) but the post-peak rearrangement at
// 28.8 mm threw a sample of 411 kN (1.50x the 1-mm-mean peak; one run), which is why the evidence
// supports 27 us for the Voronoi cases and not more.
TEST(Prestwood, VoronoiFillDensityScaledTo27usKeepsThePeakWithoutImpulses) {
  const std::filesystem::path dir = fresh_run_dir("regression-prestwood-voronoi-scaled");
  std::string desc = read_file(std::string(ARCHDEM_SOURCE_DIR) + "/tests/regression/prestwood-voronoi-regression.toml");
  const std::string shipped = "density_scaling = 9.0e-6";
  const std::size_t at = desc.find(shipped);
  ASSERT_NE(at, std::string::npos) << "the description no longer ships " << shipped;
  desc.replace(at, shipped.size(), "density_scaling = 2.7e-5");
  RegressionRun r;
  run_description_text(desc, dir, r);
  if (HasFatalFailure()) return;
  const std::vector<double>&load = r.load, &uy = r.uy;
  const std::size_t first = r.first;
  const double mean_peak = smoothed_peak_kN(load, uy, first, 1e-3);
  // The real-mass run's 1-mm-mean peak (test above).
  EXPECT_NEAR(mean_peak, kVoronoiReferenceMeanPeakKN, 0.02 * kVoronoiReferenceMeanPeakKN);
  const double largest = largest_load_past_kN(load, uy, first, 1e-4);
  EXPECT_LE(largest, 1.15 * mean_peak) << "a load impulse of " << largest << " kN on a " << mean_peak << " kN curve";
  EXPECT_LT(json_number(r.json, "steps"), 0.7 * 812140) << "scaling to 1.8x the real step must save steps";
}
