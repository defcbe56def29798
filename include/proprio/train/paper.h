// The reference figures of Popov & Klimchik 2019 (../shared/PAPER.md), in one table, for the
// `paper` column of the results and the report.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace proprio::paper {

struct Figure {
  const char* table;   ///< "detection", "isolation", "point_rmse_cm", "hardness"
  const char* method;  ///< the method's name in our results rows
  double value;
  const char* source;  ///< where in the paper
};

/// Every figure of the paper that a results row of ours reproduces.
const std::vector<Figure>& figures();

/// The paper's figure for `method` in `table`, where it has one:
/// - "detection": Table 1, frame accuracy (lr, dtree, knn, svm, mlp, threshold);
/// - "isolation": Table 2, per-sample link accuracy (threshold, iso_dtree, iso_knn, iso_mlp);
/// - "point_rmse_cm": Table 3, contact point RMSE along the robot, cm (analytical, point_nn1,
///   point_nn2);
/// - "hardness": Fig. 8, hard/soft accuracy of the FFT network (fft_mlp).
std::optional<double> figure(std::string_view table, std::string_view method);

}  // namespace proprio::paper
