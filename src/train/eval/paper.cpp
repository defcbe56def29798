#include "proprio/train/paper.h"

namespace proprio::paper {

const std::vector<Figure>& figures() {
  static const std::vector<Figure> kTable = {
      {"detection", "lr", 0.825, "Table 1"},
      {"detection", "dtree", 0.981, "Table 1"},
      {"detection", "knn", 0.987, "Table 1"},
      {"detection", "svm", 0.990, "Table 1"},
      {"detection", "mlp", 0.992, "Table 1"},
      {"detection", "threshold", 0.978, "Table 1"},
      {"isolation", "threshold", 0.165, "Table 2"},
      {"isolation", "iso_dtree", 0.700, "Table 2"},
      {"isolation", "iso_knn", 0.921, "Table 2"},
      {"isolation", "iso_mlp", 0.943, "Table 2"},
      {"point_rmse_cm", "analytical", 5.37, "Table 3"},
      {"point_rmse_cm", "point_nn1", 8.43, "Table 3"},
      {"point_rmse_cm", "point_nn2", 9.17, "Table 3"},
      {"hardness", "fft_mlp", 0.895, "Fig. 8"},
  };
  return kTable;
}

std::optional<double> figure(std::string_view table, std::string_view method) {
  for (const Figure& f : figures())
    if (table == f.table && method == f.method) return f.value;
  return std::nullopt;
}

}  // namespace proprio::paper
