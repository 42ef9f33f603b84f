// How `aviary eval mot` presents MotMetrics: a printed table and a JSON document
// (docs/metrics.md, docs/formats.md "MOT evaluation results").
#pragma once

#include <string>

#include "aviary/wild/mot_metrics.h"

namespace aviary {

// What was compared, recorded beside the figures.
struct MotReportInputs {
  std::string gt, pred;  // file names
  MotMatchOptions options;
  long gt_ignored_rows = 0;
};

// A plain-text table of every figure (undefined ratios print as "-").
std::string MotMetricsTable(const MotMetrics& metrics, const MotReportInputs& inputs);

// The figures as pretty-printed JSON ending in a newline; undefined ratios are null.
std::string MotMetricsJson(const MotMetrics& metrics, const MotReportInputs& inputs);

}  // namespace aviary
