#include "pipeline/evaluation/classification_metrics.h"

#include <cmath>
#include <limits>

namespace stepguard {

namespace {

double ratio(std::uint64_t a, std::uint64_t b) {
  return b == 0 ? std::numeric_limits<double>::quiet_NaN()
                : static_cast<double>(a) / static_cast<double>(b);
}

std::size_t column(DropOffState predicted) {
  return static_cast<std::size_t>(predicted);
}

}  // namespace

BinaryRates rates_of(const BinaryCounts& c) {
  BinaryRates r;
  r.acc = ratio(c.tp + c.tn, c.total());
  r.tpr = ratio(c.tp, c.tp + c.fn);
  r.fnr = ratio(c.fn, c.tp + c.fn);
  r.fpr = ratio(c.fp, c.fp + c.tn);
  r.tnr = ratio(c.tn, c.fp + c.tn);
  r.ppv = ratio(c.tp, c.tp + c.fp);
  return r;
}

std::size_t ConfusionMatrix::row(DropOffState label) {
  switch (label) {
    case DropOffState::kWarning:
      return 1;
    case DropOffState::kDanger:
      return 2;
    default:
      return 0;
  }
}

void ConfusionMatrix::add(DropOffState label, DropOffState predicted) {
  ++counts_[row(label)][column(predicted)];
}

void ConfusionMatrix::add(const ConfusionMatrix& other) {
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 4; ++j) {
      counts_[i][j] += other.counts_[i][j];
    }
  }
}

std::uint64_t ConfusionMatrix::count(DropOffState label, DropOffState predicted) const {
  return counts_[row(label)][column(predicted)];
}

std::uint64_t ConfusionMatrix::frames() const {
  std::uint64_t n = 0;
  for (const auto& r : counts_) {
    for (std::uint64_t c : r) {
      n += c;
    }
  }
  return n;
}

BinaryCounts ConfusionMatrix::danger_vs_others() const {
  BinaryCounts b = danger_vs_safe();
  const auto& warning = counts_[1];
  b.fp += warning[column(DropOffState::kDanger)];
  b.tn += warning[0] + warning[1] + warning[2];
  return b;
}

BinaryCounts ConfusionMatrix::danger_vs_safe() const {
  BinaryCounts b;
  const auto& safe = counts_[0];
  const auto& danger = counts_[2];
  const std::size_t d = column(DropOffState::kDanger);
  b.tp = danger[d];
  b.fn = danger[0] + danger[1] + danger[2];
  b.fp = safe[d];
  b.tn = safe[0] + safe[1] + safe[2];
  return b;
}

MeanAndError mean_and_error(const std::vector<double>& per_scene) {
  MeanAndError m;
  double sum = 0.0;
  for (double v : per_scene) {
    if (!std::isnan(v)) {
      sum += v;
      ++m.scenes;
    }
  }
  if (m.scenes == 0) {
    m.mean = m.standard_error = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  m.mean = sum / m.scenes;
  if (m.scenes > 1) {
    double squares = 0.0;
    for (double v : per_scene) {
      if (!std::isnan(v)) {
        squares += (v - m.mean) * (v - m.mean);
      }
    }
    m.standard_error = std::sqrt(squares / (m.scenes - 1)) / std::sqrt(m.scenes);
  }
  return m;
}

double f_beta(const BinaryCounts& counts, double beta) {
  const double tp = static_cast<double>(counts.tp);
  const double precision = tp / static_cast<double>(counts.tp + counts.fp);
  const double recall = tp / static_cast<double>(counts.tp + counts.fn);
  const double b2 = beta * beta;
  if (tp == 0.0) {
    return counts.tp + counts.fp == 0 || counts.tp + counts.fn == 0
               ? std::numeric_limits<double>::quiet_NaN()
               : 0.0;
  }
  return (1.0 + b2) * precision * recall / (b2 * precision + recall);
}

BinaryCounts mask_counts(const cv::Mat& truth, const cv::Mat& predicted) {
  CV_Assert(truth.size() == predicted.size() && truth.type() == CV_8U && predicted.type() == CV_8U);
  BinaryCounts counts;
  for (int v = 0; v < truth.rows; ++v) {
    const auto* t = truth.ptr<std::uint8_t>(v);
    const auto* p = predicted.ptr<std::uint8_t>(v);
    for (int u = 0; u < truth.cols; ++u) {
      const bool positive = t[u] != 0, said = p[u] != 0;
      counts.tp += positive && said;
      counts.fp += !positive && said;
      counts.tn += !positive && !said;
      counts.fn += positive && !said;
    }
  }
  return counts;
}

}  // namespace stepguard
