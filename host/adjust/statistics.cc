#include "statistics.h"

#include "free_image_rotation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace cib::adjust {

// The structure of the assembled problem, from the terms and their parameter blocks: which reduced
// columns (ascending) and which point every active term touches, where each of its Jacobian entries
// goes, and the sorted union of the reduced columns of every point. It does not change while the
// engine lives (the adjustment is not rebuilt under it), so later Assemble() calls only evaluate.
// The terms' Jacobians are stored point by point (all terms of point 0, then point 1, ..., then
// the terms without a point), so that forming N22, N21 per point reads memory in order; the terms
// themselves are evaluated in their own order (by image), where the pose terms are shared.
void StatisticsEngine::BuildStructure() {
  const std::vector<Term>& terms = adj_.terms();
  const std::vector<ParamBlock>& params = adj_.params();
  n1_ = adj_.reduced_size();
  const int ne = adj_.num_eliminated_points();
  tj_.assign(terms.size(), TermJ());
  dest_.clear();
  block_param_.clear();
  block_size_.clear();
  point_terms_.assign(ne, {});
  max_jac_ = 0;
  std::vector<std::vector<int>> term_cols(terms.size());
  std::vector<int> tmp_cols, order, slot_of;
  no_point_terms_.clear();
  for (size_t t = 0; t < terms.size(); ++t) {
    const Term& term = terms[t];
    TermJ& tj = tj_[t];
    tj.rows = term.rows;
    tj.param_off = static_cast<std::uint32_t>(block_param_.size());
    tj.dest_off = static_cast<std::uint32_t>(dest_.size());
    if (!term.active) continue;
    if (term.rows > 3) throw std::logic_error("statistics: term " + term.label + " has more than 3 residuals");
    size_t jac = 0;
    tmp_cols.clear();
    for (double* b : term.blocks) {
      const int pi = adj_.ParamIndex(b);
      block_param_.push_back(pi);
      const ParamBlock& pb = params[pi];
      block_size_.push_back(static_cast<std::uint8_t>(pb.size));
      jac += static_cast<size_t>(term.rows) * pb.size;
      if (pb.eliminated) {
        tj.point = pb.elim_index;
        continue;
      }
      for (int l = 0; l < pb.size; ++l)
        if (pb.col[l] >= 0) tmp_cols.push_back(pb.col[l]);
    }
    max_jac_ = std::max(max_jac_, jac);
    tj.k = static_cast<int>(tmp_cols.size());
    order.resize(tj.k);
    for (int i = 0; i < tj.k; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int x, int y) { return tmp_cols[x] < tmp_cols[y]; });
    slot_of.assign(tj.k, 0);
    for (int i = 0; i < tj.k; ++i) {
      slot_of[order[i]] = i;
      term_cols[t].push_back(tmp_cols[order[i]]);
    }
    // Destination of every local coordinate of every block: a reduced slot (>= 0), a point column
    // (-1 - c) or none (kFixed).
    int kk = 0;
    for (size_t bi = 0; bi < term.blocks.size(); ++bi) {
      const ParamBlock& pb = params[block_param_[tj.param_off + bi]];
      for (int l = 0; l < pb.size; ++l) {
        if (pb.col[l] < 0) dest_.push_back(kFixed);
        else if (pb.eliminated) dest_.push_back(-1 - pb.col[l]);
        else dest_.push_back(slot_of[kk++]);
      }
    }
    if (tj.point >= 0) point_terms_[tj.point].push_back(static_cast<int>(t));
    else no_point_terms_.push_back(static_cast<int>(t));
  }
  // Storage offsets, point by point.
  cols_.clear();
  slot_rows_k_.clear();
  size_t jc_size = 0, jp_size = 0, e_size = 0;
  auto place = [&](int t) {
    TermJ& tj = tj_[t];
    tj.col_off = static_cast<std::uint32_t>(cols_.size());
    tj.jc_off = static_cast<std::uint32_t>(jc_size);
    tj.jp_off = static_cast<std::uint32_t>(jp_size);
    tj.e_off = static_cast<std::uint32_t>(e_size);
    cols_.insert(cols_.end(), term_cols[t].begin(), term_cols[t].end());
    jc_size += static_cast<size_t>(tj.rows) * tj.k;
    e_size += tj.rows;
    if (tj.point >= 0) {
      jp_size += static_cast<size_t>(tj.rows) * 3;
      slot_rows_k_.push_back({tj.rows, tj.k});
    }
  };
  for (int j = 0; j < ne; ++j)
    for (int t : point_terms_[j]) place(t);
  for (int t : no_point_terms_) place(t);
  if (jc_size > std::numeric_limits<std::uint32_t>::max() || cols_.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("statistics: problem too large for 32-bit offsets");
  jc_.assign(jc_size, 0.0);
  jp_.assign(jp_size, 0.0);
  e_.assign(e_size, 0.0);
  point_cols_.assign(ne, {});
  pos_.assign(cols_.size(), -1);
  for (int j = 0; j < ne; ++j) {
    std::vector<int>& pc = point_cols_[j];
    for (int t : point_terms_[j]) pc.insert(pc.end(), term_cols[t].begin(), term_cols[t].end());
    std::sort(pc.begin(), pc.end());
    pc.erase(std::unique(pc.begin(), pc.end()), pc.end());
    for (int t : point_terms_[j])
      for (int i = 0; i < tj_[t].k; ++i)
        pos_[tj_[t].col_off + i] =
            static_cast<int>(std::lower_bound(pc.begin(), pc.end(), term_cols[t][i]) - pc.begin());
  }
  structure_built_ = true;
}

void StatisticsEngine::Assemble() {
  if (!structure_built_) BuildStructure();
  const std::vector<Term>& terms = adj_.terms();
  const int ne = adj_.num_eliminated_points();
  reduced_lambda_ = std::nan("");

  // 1. In the terms' order: evaluate every active term (whitened residual and Jacobian), store the
  //    reduced part (columns of S) and the point part, and add it to N11, g1 (g = J^T e).
  n11_.setZero(n1_, n1_);
  g1_.setZero(n1_);
  cost_ = 0.0;
  std::vector<double> jac_buf(max_jac_);
  std::vector<double*> jac_ptrs;
  std::vector<const double*> pars;
  for (size_t t = 0; t < terms.size(); ++t) {
    const Term& term = terms[t];
    TermJ& tj = tj_[t];
    if (!term.active) continue;
    const std::uint8_t* sizes = block_size_.data() + tj.param_off;
    jac_ptrs.clear();
    size_t off = 0;
    for (size_t bi = 0; bi < term.blocks.size(); ++bi) {
      jac_ptrs.push_back(jac_buf.data() + off);
      off += static_cast<size_t>(term.rows) * sizes[bi];
    }
    pars.assign(term.blocks.begin(), term.blocks.end());
    if (!term.cost->Evaluate(pars.data(), tj.e, jac_ptrs.data()))
      throw std::runtime_error("statistics: residual " + term.label + " cannot be evaluated (point behind the camera?)");
    double* jc = jc_.data() + tj.jc_off;
    double* jp = tj.point >= 0 ? jp_.data() + tj.jp_off : nullptr;
    const int* dest = dest_.data() + tj.dest_off;
    for (size_t bi = 0; bi < term.blocks.size(); ++bi) {
      const int size = sizes[bi];
      const double* jb = jac_ptrs[bi];
      for (int l = 0; l < size; ++l, ++dest) {
        if (*dest == kFixed) continue;
        if (*dest >= 0)
          for (int r = 0; r < tj.rows; ++r) jc[r * tj.k + *dest] = jb[r * size + l];
        else
          for (int r = 0; r < tj.rows; ++r) jp[r * 3 + (-1 - *dest)] = jb[r * size + l];
      }
    }
    const int* c = cols_.data() + tj.col_off;
    for (int r = 0; r < tj.rows; ++r) {
      e_[tj.e_off + r] = tj.e[r];
      cost_ += 0.5 * tj.e[r] * tj.e[r];
      const double* ar = jc + r * tj.k;
      for (int i = 0; i < tj.k; ++i) {
        g1_(c[i]) += ar[i] * tj.e[r];
        double* col = n11_.col(c[i]).data();
        for (int j = 0; j < tj.k; ++j) col[c[j]] += ar[i] * ar[j];
      }
    }
  }

  // 2. N22_j, N21_j and g2_j per point, reading the point-by-point storage in order.
  n22_.assign(ne, Eigen::Matrix3d::Zero());
  n21_.resize(ne);
  g2_.assign(ne, Eigen::Vector3d::Zero());
  const double* jp = jp_.data();
  const double* a = jc_.data();
  const int* pos = pos_.data();
  const double* e = e_.data();
  const std::pair<int, int>* slot = slot_rows_k_.data();
  for (int j = 0; j < ne; ++j) {
    Eigen::Matrix3d& n22 = n22_[j];
    Eigen::Vector3d& g2 = g2_[j];
    Eigen::Matrix<double, 3, Eigen::Dynamic>& n21 = n21_[j];
    n21.setZero(3, static_cast<int>(point_cols_[j].size()));
    for (size_t n = 0; n < point_terms_[j].size(); ++n, ++slot) {
      const int rows = slot->first, k = slot->second;
      for (int r = 0; r < rows; ++r) {
        const Eigen::Map<const Eigen::Vector3d> ap(jp + r * 3);
        n22 += ap * ap.transpose();
        g2 += ap * e[r];
        for (int i = 0; i < k; ++i) n21.col(pos[i]) += ap * a[r * k + i];
      }
      jp += rows * 3;
      a += rows * k;
      pos += k;
      e += rows;
    }
  }
}

// The reduction of eq. (36) with Marquardt damping lambda on the diagonal of N (0: plain). Each
// point subtracts N12 N22^-1 N21 = M^T M with M = L^-1 N21 (N22 = L L^T), a rank-3 update formed on
// the lower triangle of S only (its columns are sorted, so pc[a] >= pc[b] for a >= b) and mirrored
// once at the end.
void StatisticsEngine::Reduce(double lambda) {
  const int ne = static_cast<int>(n22_.size());
  s_ = n11_;
  if (lambda > 0.0) s_.diagonal() *= (1.0 + lambda);
  n22_inv_.assign(ne, Eigen::Matrix3d::Zero());
  w_.resize(ne);
  point_singular_.assign(ne, false);
  Eigen::Matrix<double, 3, Eigen::Dynamic> m;
  for (int j = 0; j < ne; ++j) {
    Eigen::Matrix3d n22 = n22_[j];
    if (lambda > 0.0) n22.diagonal() *= (1.0 + lambda);
    Eigen::LLT<Eigen::Matrix3d> llt(n22);
    if (llt.info() != Eigen::Success || !(std::abs(n22.determinant()) > 1e-18 * std::pow(n22.trace(), 3))) {
      point_singular_[j] = true;
      continue;
    }
    n22_inv_[j] = llt.solve(Eigen::Matrix3d::Identity());
    w_[j].noalias() = n22_inv_[j] * n21_[j];
    m = llt.matrixL().solve(n21_[j]);
    const std::vector<int>& pc = point_cols_[j];
    const int k = static_cast<int>(pc.size());
    for (int b = 0; b < k; ++b) {
      double* col = s_.col(pc[b]).data();
      const double m0 = m(0, b), m1 = m(1, b), m2 = m(2, b);
      for (int a = b; a < k; ++a) col[pc[a]] -= m(0, a) * m0 + m(1, a) * m1 + m(2, a) * m2;
    }
  }
  for (int c = 0; c < n1_; ++c)
    for (int r = 0; r < c; ++r) s_(r, c) = s_(c, r);
  reduced_lambda_ = lambda;
}

void StatisticsEngine::EnsureReduced(double lambda) {
  if (!(reduced_lambda_ == lambda)) Reduce(lambda);
}

bool StatisticsEngine::SolveStep(double lambda, Eigen::VectorXd* dx1, std::vector<Eigen::Vector3d>* dx2) {
  EnsureReduced(lambda);
  const int ne = static_cast<int>(n22_.size());
  for (int j = 0; j < ne; ++j)
    if (point_singular_[j]) return false;
  // (N + lambda D) dx = -g, points eliminated: S dx1 = -g1 + sum N12 N22^-1 g2 (eq. 36), then eq. 37.
  Eigen::VectorXd rhs = -g1_;
  for (int j = 0; j < ne; ++j) {
    const Eigen::VectorXd add = w_[j].transpose() * g2_[j];  // N12 N22^-1 g2 on the point's columns
    const std::vector<int>& pc = point_cols_[j];
    for (size_t a = 0; a < pc.size(); ++a) rhs(pc[a]) += add(a);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(s_);
  if (llt.info() != Eigen::Success) return false;
  *dx1 = llt.solve(rhs);
  dx2->assign(ne, Eigen::Vector3d::Zero());
  for (int j = 0; j < ne; ++j) {
    const std::vector<int>& pc = point_cols_[j];
    Eigen::VectorXd x(pc.size());
    for (size_t a = 0; a < pc.size(); ++a) x(a) = (*dx1)(pc[a]);
    (*dx2)[j] = -n22_inv_[j] * (g2_[j] + n21_[j] * x);
  }
  return dx1->allFinite();
}

std::vector<std::string> StatisticsEngine::RankDefects() {
  EnsureReduced(0.0);
  std::vector<std::string> defects;
  const std::vector<ParamBlock>& params = adj_.params();
  std::vector<std::string> col_name(n1_);
  for (const ParamBlock& pb : params)
    if (!pb.eliminated)
      for (int l = 0; l < pb.size; ++l)
        if (pb.col[l] >= 0) col_name[pb.col[l]] = pb.name + "." + pb.coord_names[l];
  for (const ParamBlock& pb : params)
    if (pb.eliminated && point_singular_[pb.elim_index]) defects.push_back("point " + pb.name);
  if (n1_ == 0) return defects;
  // Scale to a unit diagonal so that angles (rad) and lengths (m) compare, then pivoted LDL^T:
  // a pivot that falls to ~0 marks a column that the previous ones already determine.
  Eigen::VectorXd d = s_.diagonal();
  for (int i = 0; i < n1_; ++i)
    if (!(d(i) > 0.0)) defects.push_back(col_name[i] + " (no observation constrains it)");
  if (!defects.empty()) return defects;
  const Eigen::VectorXd inv = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = inv.asDiagonal() * s_ * inv.asDiagonal();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(scaled);
  const Eigen::VectorXd piv = ldlt.vectorD();
  Eigen::VectorXi perm = ldlt.transpositionsP() * Eigen::VectorXi::LinSpaced(n1_, 0, n1_ - 1);
  // Which column the pivoting meets last is a matter of rounding, so each defect also names the
  // columns that move with it: the null direction P^T L^-T e_i of that pivot (scaled units), its
  // largest components first.
  const Eigen::MatrixXd lt = ldlt.matrixU();
  for (int i = 0; i < n1_; ++i) {
    if (piv(i) > 1e-10) continue;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n1_);
    x(i) = 1.0;
    x.head(i + 1) = lt.topLeftCorner(i + 1, i + 1).triangularView<Eigen::UnitUpper>().solve(x.head(i + 1));
    std::vector<int> with;
    for (int j = 0; j < i; ++j)
      if (std::abs(x(j)) >= 0.1 * std::abs(x(i))) with.push_back(j);
    std::sort(with.begin(), with.end(), [&](int a, int b) { return std::abs(x(a)) > std::abs(x(b)); });
    std::string name = col_name[perm(i)];
    for (size_t k = 0; k < with.size() && k < 3; ++k) name += (k ? ", " : " (moves with ") + col_name[perm(with[k])];
    if (!with.empty()) name += with.size() > 3 ? ", ...)" : ")";
    defects.push_back(name);
  }
  return defects;
}

Statistics StatisticsEngine::Finish() {
  EnsureReduced(0.0);
  const std::vector<Term>& terms = adj_.terms();
  Statistics st;
  const int ne = adj_.num_eliminated_points();
  for (int j = 0; j < ne; ++j)
    if (point_singular_[j]) throw std::runtime_error("statistics: a tie point is not determined (singular 3x3 block)");
  Eigen::LLT<Eigen::MatrixXd> llt(s_);
  if (llt.info() != Eigen::Success) throw std::runtime_error("statistics: the reduced normal matrix is singular");
  st.q_reduced = llt.solve(Eigen::MatrixXd::Identity(n1_, n1_));
  const Eigen::MatrixXd& q11 = st.q_reduced;
  st.q_points.assign(ne, Eigen::Matrix3d::Zero());
  std::vector<Eigen::MatrixXd> q21(ne);
  for (int j = 0; j < ne; ++j) {
    const std::vector<int>& pc = point_cols_[j];
    const int k = static_cast<int>(pc.size());
    Eigen::MatrixXd q11_sub(k, k);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) q11_sub(a, b) = q11(pc[a], pc[b]);
    q21[j] = -w_[j] * q11_sub;                                      // 3 x k
    st.q_points[j] = n22_inv_[j] - q21[j] * w_[j].transpose();      // N22^-1 + W Q11 W^T
  }
  st.point_cols = point_cols_;
  st.q_point_reduced = q21;
  // Redundancy numbers: r = 1 - a^T Q a per whitened row a (eq. 51 with Q_ll = I after whitening).
  st.r.assign(terms.size(), {0, 0, 0});
  st.e.assign(terms.size(), {0, 0, 0});
  st.w.assign(terms.size(), {0, 0, 0});
  double vtpv = 0.0;
  int rows = 0;
  for (size_t t = 0; t < terms.size(); ++t) {
    if (!terms[t].active) continue;
    const TermJ& tj = tj_[t];
    const int* c = cols_.data() + tj.col_off;
    const double* a = jc_.data() + tj.jc_off;
    const int* pos = pos_.data() + tj.col_off;
    for (int r = 0; r < tj.rows; ++r) {
      const double* ar = a + r * tj.k;
      double q = 0.0;
      for (int i = 0; i < tj.k; ++i) {
        double s = 0.0;
        for (int j = 0; j < tj.k; ++j) s += q11(c[i], c[j]) * ar[j];
        q += ar[i] * s;
      }
      if (tj.point >= 0) {
        const Eigen::Map<const Eigen::Vector3d> ap(jp_.data() + tj.jp_off + r * 3);
        q += ap.dot(st.q_points[tj.point] * ap);
        const Eigen::MatrixXd& q21j = q21[tj.point];
        for (int i = 0; i < tj.k; ++i) q += 2.0 * ap.dot(q21j.col(pos[i])) * ar[i];
      }
      st.r[t][r] = 1.0 - q;
      st.e[t][r] = tj.e[r];
      vtpv += tj.e[r] * tj.e[r];
      ++rows;
    }
  }
  st.rows = rows;
  st.unknowns = n1_ + 3 * ne;
  st.redundancy = rows - st.unknowns;
  st.sigma0 = st.redundancy > 0 ? std::sqrt(vtpv / st.redundancy) : 0.0;
  // Standardized residuals, eq. (52): w = -v / (sigma_l sqrt(r)) = -e / sqrt(r).
  for (size_t t = 0; t < terms.size(); ++t)
    for (int r = 0; r < tj_[t].rows; ++r)
      st.w[t][r] = st.r[t][r] > 1e-12 ? -st.e[t][r] / std::sqrt(st.r[t][r]) : 0.0;
  st.valid = true;
  return st;
}

// ---- Adjustment members that read the statistics ----

StatisticsEngine& Adjustment::Engine() {
  if (!engine_) engine_ = std::make_unique<StatisticsEngine>(*this);
  return *engine_;
}

const Statistics& Adjustment::ComputeStatistics() {
  StatisticsEngine& engine = Engine();
  engine.Assemble();
  stats_ = engine.Finish();
  return stats_;
}

void Adjustment::CheckDatumNumeric() {
  StatisticsEngine& engine = Engine();
  engine.Assemble();
  const std::vector<std::string> defects = engine.RankDefects();
  if (defects.empty()) return;
  std::string list;
  for (size_t i = 0; i < defects.size() && i < 5; ++i) list += (i ? ", " : "") + defects[i];
  if (defects.size() > 5) list += ", ... (" + std::to_string(defects.size()) + " in all)";
  throw InputError("datum", "rank deficient at the initial values, not determined: " + list);
}

double Adjustment::CofactorSigma(const double* data, int local) const {
  const int idx = ParamIndex(data);
  if (idx < 0 || !stats_.valid) return 0.0;
  const ParamBlock& pb = params_[idx];
  if (pb.col[local] < 0) return 0.0;
  const double q = pb.eliminated ? stats_.q_points[pb.elim_index](local, local)
                                 : stats_.q_reduced(pb.col[local], pb.col[local]);
  return std::sqrt(std::max(q, 0.0));
}

double Adjustment::Sigma(const double* data, int local) const { return stats_.sigma0 * CofactorSigma(data, local); }

Eigen::Matrix3d Adjustment::PointCofactor(int point) const {
  const ParamBlock& pb = params_[ParamIndex(points_[point].data())];
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  if (!stats_.valid) return c;
  if (pb.eliminated) return stats_.q_points[pb.elim_index];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (pb.col[a] >= 0 && pb.col[b] >= 0) c(a, b) = stats_.q_reduced(pb.col[a], pb.col[b]);
  return c;
}

Eigen::Matrix3d Adjustment::PointCovariance(int point) const {
  return stats_.sigma0 * stats_.sigma0 * PointCofactor(point);
}

Eigen::MatrixXd Adjustment::ReducedCovariance(const std::vector<std::pair<const double*, int>>& coords) const {
  const int n = static_cast<int>(coords.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  if (!stats_.valid) return c;
  std::vector<int> cols(n);
  for (int i = 0; i < n; ++i) {
    const ParamBlock& pb = params_[ParamIndex(coords[i].first)];
    cols[i] = pb.eliminated ? -1 : pb.col[coords[i].second];
  }
  const double s2 = stats_.sigma0 * stats_.sigma0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (cols[i] >= 0 && cols[j] >= 0) c(i, j) = s2 * stats_.q_reduced(cols[i], cols[j]);
  return c;
}

bool Adjustment::FreeImageOpkCovariance(int b, int i, Eigen::Matrix3d* cov) const {
  const double* im = images_[image_offset_[b] + i].data();
  const Eigen::Matrix3d q = ReducedCovariance({{im, 0}, {im, 1}, {im, 2}});  // of the increment
  const Eigen::Matrix3d m = FreeRotationTangent(im[0], im[1], im[2]);   // d increment / d(omega, phi, kappa)
  cov->setZero();
  // phi's axis is orthogonal to omega's and kappa's: phi's change is its component of the increment,
  // defined at any attitude. The linearisation of omega and kappa fails within a few sigma of the pole.
  const Eigen::Vector3d axis = m.col(1).normalized();
  const double var_phi = axis.dot(q * axis);
  if (std::abs(std::cos(im[1])) < std::max(kGimbalLockCos, 3.0 * std::sqrt(std::max(var_phi, 0.0)))) {
    (*cov)(1, 1) = var_phi;
    return false;
  }
  const Eigen::Matrix3d minv = m.inverse();
  *cov = minv * q * minv.transpose();
  return true;
}

Eigen::Matrix<double, 4, 6> Adjustment::MeanCorrelations(int block) const {
  Eigen::Matrix<double, 4, 6> sum = Eigen::Matrix<double, 4, 6>::Zero();
  Eigen::Matrix<double, 4, 6> count = Eigen::Matrix<double, 4, 6>::Zero();
  if (!stats_.valid || !project_.blocks[block].circular) return sum;
  const ParamBlock& bp = params_[ParamIndex(blocks_[block].data())];
  const Eigen::MatrixXd& q = stats_.q_reduced;
  for (int a = 0; a < 4; ++a) {
    const int ca = bp.col[a];
    if (ca < 0) continue;
    // Image parameters of this block.
    for (size_t i = 0; i < project_.blocks[block].images.size(); ++i) {
      const ParamBlock& ip = params_[ParamIndex(images_[image_offset_[block] + i].data())];
      for (int k = 0; k < 3; ++k) {
        const int ck = ip.col[k];
        if (ck < 0) continue;
        sum(a, k) += std::abs(q(ca, ck)) / std::sqrt(q(ca, ca) * q(ck, ck));
        count(a, k) += 1;
      }
    }
    // Points observed by this block (their Q21 has the block's columns).
    for (const ParamBlock& pp : params_) {
      if (!pp.eliminated) continue;
      const int j = pp.elim_index;
      const std::vector<int>& pc = stats_.point_cols[j];
      auto it = std::lower_bound(pc.begin(), pc.end(), ca);
      if (it == pc.end() || *it != ca) continue;
      const int pos = static_cast<int>(it - pc.begin());
      for (int c = 0; c < 3; ++c) {
        sum(a, 3 + c) += std::abs(stats_.q_point_reduced[j](c, pos)) / std::sqrt(q(ca, ca) * stats_.q_points[j](c, c));
        count(a, 3 + c) += 1;
      }
    }
  }
  for (int a = 0; a < 4; ++a)
    for (int k = 0; k < 6; ++k)
      if (count(a, k) > 0) sum(a, k) /= count(a, k);
  return sum;
}

Reliability Adjustment::RowReliability(int t, int row) const {
  Reliability rel;
  const double r = stats_.r[t][row];
  if (!(r > 1e-12)) return rel;
  rel.controllability = options_.delta0 / std::sqrt(r);                  // eq. (58)
  double sigma_l = 1.0;
  if (terms_[t].kind == TermKind::kImage) sigma_l = project_.observations[terms_[t].index].sigma_px;
  rel.internal_px = sigma_l * rel.controllability;                       // eq. (57)
  rel.sensitivity = std::sqrt(std::max(0.0, (1.0 - r) / r)) * options_.delta0;  // eq. (63)
  return rel;
}

int Adjustment::FullColumn(int param, int local) const {
  const ParamBlock& pb = params_[param];
  if (pb.col[local] < 0) return -1;
  return pb.eliminated ? n_reduced_ + 3 * pb.elim_index + pb.col[local] : pb.col[local];
}

void Adjustment::DenseReference(Eigen::MatrixXd* q_full, std::vector<std::array<double, 3>>* r) const {
  const int u = n_reduced_ + 3 * n_eliminated_;
  if (u > 3000) throw std::length_error("DenseReference: problem too large");
  int rows = 0;
  for (const Term& t : terms_)
    if (t.active) rows += t.rows;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(rows, u);
  std::vector<int> row_of_term(terms_.size(), -1);
  int row = 0;
  for (size_t t = 0; t < terms_.size(); ++t) {
    const Term& term = terms_[t];
    if (!term.active) continue;
    row_of_term[t] = row;
    std::vector<std::vector<double>> jac(term.blocks.size());
    std::vector<double*> ptrs;
    for (size_t b = 0; b < term.blocks.size(); ++b) {
      jac[b].assign(term.rows * params_[ParamIndex(term.blocks[b])].size, 0.0);
      ptrs.push_back(jac[b].data());
    }
    double e[3];
    std::vector<const double*> pars(term.blocks.begin(), term.blocks.end());
    term.cost->Evaluate(pars.data(), e, ptrs.data());
    for (size_t b = 0; b < term.blocks.size(); ++b) {
      const int pi = ParamIndex(term.blocks[b]);
      const int size = params_[pi].size;
      for (int l = 0; l < size; ++l) {
        const int col = FullColumn(pi, l);
        if (col < 0) continue;
        for (int rr = 0; rr < term.rows; ++rr) j(row + rr, col) = jac[b][rr * size + l];
      }
    }
    row += term.rows;
  }
  const Eigen::MatrixXd n = j.transpose() * j;
  *q_full = n.ldlt().solve(Eigen::MatrixXd::Identity(u, u));
  r->assign(terms_.size(), {0, 0, 0});
  for (size_t t = 0; t < terms_.size(); ++t) {
    if (row_of_term[t] < 0) continue;
    for (int rr = 0; rr < terms_[t].rows; ++rr) {
      const Eigen::RowVectorXd a = j.row(row_of_term[t] + rr);
      (*r)[t][rr] = 1.0 - (a * (*q_full) * a.transpose())(0, 0);
    }
  }
}

}  // namespace cib::adjust
