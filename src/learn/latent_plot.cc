#include "llctrack/learn/latent_plot.h"

#include <iomanip>
#include <sstream>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/plot.h"

namespace llctrack {

std::vector<int> MostResponsibleCluster(const LatentModel& model, const Eigen::MatrixXd& poses) {
  const Eigen::MatrixXd responsibilities = model.PoseResponsibilities(poses);
  std::vector<int> cluster(responsibilities.rows());
  for (Eigen::Index n = 0; n < responsibilities.rows(); ++n) {
    responsibilities.row(n).maxCoeff(&cluster[n]);
  }
  return cluster;
}

namespace {

void DrawLatentPair(plot::Axes& axes, int a, int b, const LatentModel& model,
                    const Eigen::MatrixXd& latent, const std::vector<int>& cluster) {
  axes.SetXLabel("g" + std::to_string(a + 1));
  axes.SetYLabel("g" + std::to_string(b + 1));
  axes.SetEqualAspect(true);
  axes.SetLegend(false);
  for (int s = 0; s < model.num_components(); ++s) {
    std::vector<Eigen::Index> rows;
    for (size_t n = 0; n < cluster.size(); ++n) {
      if (cluster[n] == s) rows.push_back(static_cast<Eigen::Index>(n));
    }
    Eigen::VectorXd x(rows.size()), y(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      x[i] = latent(rows[i], a);
      y[i] = latent(rows[i], b);
    }
    const plot::Rgb color = plot::PaletteColor(s);
    axes.Scatter(x, y, color);
    const LatentCluster& gaussian = model.clusters()[s];
    Eigen::Matrix2d covariance;
    covariance << gaussian.covariance(a, a), gaussian.covariance(a, b), gaussian.covariance(b, a),
        gaussian.covariance(b, b);
    axes.Ellipse(Eigen::Vector2d(gaussian.mean[a], gaussian.mean[b]), covariance, 2.0, color);
  }
}

}  // namespace

void SaveLatentPlot(const std::string& path, const LatentModel& model,
                    const Eigen::MatrixXd& latent, const std::vector<int>& cluster) {
  const int dims = static_cast<int>(latent.cols());
  LLCTRACK_CHECK(dims >= 2 && dims == model.latent_dim());
  LLCTRACK_CHECK(static_cast<Eigen::Index>(cluster.size()) == latent.rows());
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < dims; ++a) {
    for (int b = a + 1; b < dims; ++b) pairs.emplace_back(a, b);
  }
  plot::Figure figure(1, static_cast<int>(pairs.size()));
  figure.SetTitle("Latent space: " + std::to_string(latent.rows()) + " training frames, " +
                  std::to_string(model.num_components()) + " clusters (2-sigma ellipses)");
  for (size_t p = 0; p < pairs.size(); ++p) {
    DrawLatentPair(figure.panel(0, static_cast<int>(p)), pairs[p].first, pairs[p].second, model,
                   latent, cluster);
  }
  figure.SavePng(path);
}

void WriteLatentCsv(const std::string& path, const Eigen::MatrixXd& latent,
                    const std::vector<int>& cluster, const std::vector<std::string>& clip_of_row) {
  LLCTRACK_CHECK(static_cast<Eigen::Index>(cluster.size()) == latent.rows());
  LLCTRACK_CHECK(static_cast<Eigen::Index>(clip_of_row.size()) == latent.rows());
  std::ostringstream out;
  out << "frame,clip,cluster";
  for (Eigen::Index k = 0; k < latent.cols(); ++k) out << ",g" << k + 1;
  out << '\n' << std::setprecision(9);
  for (Eigen::Index n = 0; n < latent.rows(); ++n) {
    out << n << ',' << clip_of_row[n] << ',' << cluster[n];
    for (Eigen::Index k = 0; k < latent.cols(); ++k) out << ',' << latent(n, k);
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace llctrack
