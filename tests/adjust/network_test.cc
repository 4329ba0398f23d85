// A network of set-ups adjusted together (docs/adjust.md "Set-ups"): poses recovered within their
// sigma, sigma0 as injected, the tie statistics, a weak tie named, and the set-up cost's Jacobian.
#include <cmath>

#include <gtest/gtest.h>

#include "adjustment.h"
#include "setup_frame_cost.h"
#include "simulate_network.h"

namespace cib::adjust {
namespace {

struct Solved {
  NetworkTruth truth;
  std::unique_ptr<Adjustment> adj;
  SolveReport report;
};

Solved Solve(const NetworkScenario& s) {
  Solved out;
  Project p = MakeNetworkProject(s, &out.truth);
  out.adj = std::make_unique<Adjustment>(std::move(p));
  out.report = out.adj->Solve();
  return out;
}

// Every free coordinate of every set-up's pose within 3 sigma of the truth; sigma0 within 10 % of 1.
void ExpectPosesWithinSigma(const Solved& r, int free_per_setup) {
  ASSERT_TRUE(r.report.converged) << r.report.message;
  const Statistics& st = r.adj->statistics();
  ASSERT_TRUE(st.valid);
  EXPECT_NEAR(st.sigma0, 1.0, 0.1);
  int checked = 0;
  for (int s = 1; s < r.adj->num_setups(); ++s) {
    const double* v = r.adj->setup_params(s);
    for (int k = 0; k < 6; ++k) {
      const double sigma = r.adj->Sigma(v, k);
      if (sigma == 0.0) {
        EXPECT_DOUBLE_EQ(v[k], r.truth.setups[s][k]) << "held coordinate " << k << " of set-up " << s;
        continue;
      }
      ++checked;
      EXPECT_LT(std::abs(v[k] - r.truth.setups[s][k]), 3.0 * sigma)
          << "set-up " << s << " coordinate " << k << ": " << v[k] << " truth " << r.truth.setups[s][k] << " sigma " << sigma;
      EXPECT_LT(sigma, k < 3 ? DegToRad(0.5) : 0.05) << "set-up " << s << " coordinate " << k;
    }
  }
  EXPECT_EQ(checked, free_per_setup * (r.adj->num_setups() - 1));
}

TEST(Network, ThreeSetupsRecoverTheirPosesWithinSigma) {
  NetworkScenario s;
  s.setups = 3;
  const Solved r = Solve(s);
  ExpectPosesWithinSigma(r, 6);
  const std::vector<SetupTie> ties = r.adj->Ties();
  ASSERT_GE(ties.size(), 2u);
  for (const SetupTie& t : ties) {
    EXPECT_GT(t.targets, 10) << t.a << "-" << t.b;
    EXPECT_FALSE(t.weak) << t.reason;
    EXPECT_GT(t.sigma_position_m, 0.0);
    EXPECT_GT(t.sigma_rotation_deg, 0.0);
  }
  // The datum set-up is held exactly, and a project frame is its frame.
  for (int k = 0; k < 6; ++k) EXPECT_EQ(r.adj->setup_params(0)[k], 0.0);
}

TEST(Network, LevelledSetupsHaveFourParameters) {
  NetworkScenario s;
  s.setups = 2;
  s.levelled = true;
  const Solved r = Solve(s);
  ExpectPosesWithinSigma(r, 4);
  EXPECT_EQ(r.adj->setup_params(1)[0], 0.0);
  EXPECT_EQ(r.adj->setup_params(1)[2], 0.0);
}

// A set-up sharing only 3 targets is still solved, but its tie is named weak, in the result's ties
// and warnings; the others are not.
TEST(Network, AWeakTieIsNamed) {
  NetworkScenario s;
  s.setups = 3;
  s.weak_setup = 2;
  s.weak_targets = 3;
  s.seed = 2;  // with seed 1 the cut leaves S3's own geometry rank deficient: the rank check names it
  const Solved r = Solve(s);
  ASSERT_TRUE(r.report.converged);
  const project::Result res = r.adj->MakeResult(r.report);
  ASSERT_EQ(res.setups.size(), 3u);
  EXPECT_TRUE(res.setups[0].datum);
  ASSERT_TRUE(res.setups[2].sigma.has_value());
  int weak = 0;
  double strong_sigma = 0.0, weak_sigma = 0.0;
  for (const project::TieResult& t : res.ties) {
    const bool with_s3 = t.a == "S3" || t.b == "S3";
    if (!with_s3) {
      EXPECT_FALSE(t.weak) << t.a << "-" << t.b << ": " << t.reason;
    } else {
      EXPECT_LE(t.targets, 3);
    }
    if (t.weak) {
      ++weak;
      weak_sigma = *t.sigma_position_m;
    } else if (!with_s3) {
      strong_sigma = *t.sigma_position_m;
    }
  }
  EXPECT_EQ(weak, 1);  // the one tie that holds S3 to the network
  bool warned = false;
  for (const std::string& w : res.warnings) warned |= w.find("tie ") == 0 && w.find("S3") != std::string::npos && w.find("weak") != std::string::npos;
  EXPECT_TRUE(warned);
  // The weak tie fixes the relative position much less well than the strong one.
  EXPECT_GT(weak_sigma, 2.0 * strong_sigma);
  // Without the cut, S3's ties are strong.
  s.weak_setup = -1;
  const Solved whole = Solve(s);
  for (const SetupTie& t : whole.adj->Ties()) EXPECT_FALSE(t.weak) << t.a << "-" << t.b << ": " << t.reason;
}

// A set-up with no target in common with the others cannot be placed: the rank check names it.
TEST(Network, AnUntiedSetupIsRefusedByName) {
  NetworkScenario s;
  s.setups = 2;
  s.weak_setup = 1;
  s.weak_targets = 0;
  NetworkTruth truth;
  Project p = MakeNetworkProject(s, &truth);
  try {
    Adjustment adj(std::move(p));
    FAIL() << "no refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("S2"), std::string::npos) << e.what();
  }
}

// The wrapper's Jacobian (chain rule through the set-up's pose) against numeric differences.
TEST(Network, SetupFrameCostJacobianMatchesNumeric) {
  NetworkScenario s;
  s.setups = 2;
  NetworkTruth truth;
  const Project p = MakeNetworkProject(s, &truth);
  Adjustment adj(p);
  const Term* term = nullptr;
  for (const Term& t : adj.terms())
    if (t.kind == TermKind::kImage && t.blocks.size() == 5) term = &t;
  ASSERT_NE(term, nullptr);
  const std::vector<int32_t>& sizes = term->cost->parameter_block_sizes();
  std::vector<std::vector<double>> values;
  for (size_t b = 0; b < sizes.size(); ++b) values.emplace_back(term->blocks[b], term->blocks[b] + sizes[b]);
  std::vector<const double*> ptr;
  for (auto& v : values) ptr.push_back(v.data());
  std::vector<std::vector<double>> jac;
  std::vector<double*> jptr;
  for (int32_t n : sizes) jac.emplace_back(2 * n);
  for (auto& j : jac) jptr.push_back(j.data());
  double e[2];
  ASSERT_TRUE(term->cost->Evaluate(ptr.data(), e, jptr.data()));
  for (size_t b = 0; b < sizes.size(); ++b)
    for (int k = 0; k < sizes[b]; ++k) {
      const double h = 1e-6, v0 = values[b][k];
      double ep[2], em[2];
      values[b][k] = v0 + h;
      term->cost->Evaluate(ptr.data(), ep, nullptr);
      values[b][k] = v0 - h;
      term->cost->Evaluate(ptr.data(), em, nullptr);
      values[b][k] = v0;
      for (int r = 0; r < 2; ++r) {
        const double num = (ep[r] - em[r]) / (2 * h);
        EXPECT_NEAR(jac[b][r * sizes[b] + k], num, 1e-4 * (1.0 + std::abs(num))) << "block " << b << " coord " << k;
      }
    }
}

}  // namespace
}  // namespace cib::adjust
