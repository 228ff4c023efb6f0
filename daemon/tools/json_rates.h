#pragma once

#include <cmath>
#include <cstdio>

#include "pipeline/evaluation/classification_metrics.h"

namespace stepguard {

// Writes "name":{"acc":..,"tpr":..,...} to a JSON stream; -1 stands for a rate without
// frames of its kind (NaN has no JSON spelling).
inline void json_rates(std::FILE* out, const char* name, const BinaryRates& r) {
  const auto v = [](double x) { return std::isnan(x) ? -1.0 : x; };
  std::fprintf(out,
               "\"%s\":{\"acc\":%.6f,\"tpr\":%.6f,\"fpr\":%.6f,\"fnr\":%.6f,\"tnr\":%.6f,"
               "\"ppv\":%.6f}",
               name, v(r.acc), v(r.tpr), v(r.fpr), v(r.fnr), v(r.tnr), v(r.ppv));
}

}  // namespace stepguard
