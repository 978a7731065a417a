// Piece types on the real pre-warped photos (real_types.hpp): a per-type appearance model of
// one set, measured on other positions of it per square and as the home-rank order check.
#include "chessarm/vision/real_types.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>

#include "chessarm/vision/piece_types.hpp"

namespace chessarm::vision {
namespace {

using board::PieceType;

constexpr int kWindow = 32;      // feature window [px] for 1.6 x 1.6 squares
constexpr double kSpan = 1.6;    // window side [squares]
constexpr double kShift = 0.25;  // window centre moved away from the image centre [squares]
constexpr int kSmall = 12;       // downscaled mask
constexpr int kCells = 4;        // gradient cells per side
constexpr int kBins = 8;         // orientation bins (unsigned)
constexpr int kPcaDims = 40;

// The window around square (file, rank) of a pre-warped image (a1 bottom left), turned so that
// the direction away from the image centre (where an overhead camera sees a piece lean) points
// up, its centre moved that way by kShift squares.
cv::Mat window(const cv::Mat& bgr, int file, int rank) {
  const double k = bgr.cols / 8.0;
  cv::Point2d c((file + 0.5) * k - 0.5, (7 - rank + 0.5) * k - 0.5);
  const cv::Point2d mid((bgr.cols - 1) / 2.0, (bgr.rows - 1) / 2.0);
  const cv::Point2d out = c - mid;
  const double r = std::hypot(out.x, out.y);
  const double angle = r > 1e-6 ? std::atan2(out.y, out.x) * 180 / M_PI + 90 : 0;
  if (r > 1e-6) c += out * (kShift * k / r);
  cv::Mat M = cv::getRotationMatrix2D(c, angle, kWindow / (kSpan * k));
  M.at<double>(0, 2) += kWindow / 2.0 - c.x;
  M.at<double>(1, 2) += kWindow / 2.0 - c.y;
  cv::Mat w;
  cv::warpAffine(bgr, w, M, cv::Size(kWindow, kWindow), cv::INTER_AREA, cv::BORDER_REPLICATE);
  return w;
}

// The piece's pixels: strongly saturated (the set's pieces are orange and green; its light
// squares are cream, saturation up to ~0.5), the connected part nearest the window's centre.
cv::Mat piece_mask(const cv::Mat& hsv) {
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  cv::Mat s;
  ch[1].convertTo(s, CV_32F, 1 / 255.0);
  cv::Mat soft = cv::min(cv::max((s - 0.55) / 0.15, 0.0), 1.0);
  cv::Mat hard = soft > 0.5, labels;
  const int n = cv::connectedComponents(hard, labels, 8, CV_32S);
  int best = -1;
  double best_d = 1e9;
  for (int y = 0; y < labels.rows; ++y) {
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      const double d = std::hypot(x - kWindow / 2.0, y - (kWindow / 2.0 + kShift / kSpan * kWindow));
      if (d < best_d) best_d = d, best = l;
    }
  }
  cv::Mat keep = labels == best;
  if (best < 0 || n < 2) keep = cv::Mat::zeros(labels.size(), CV_8U);
  cv::dilate(keep, keep, cv::Mat());
  cv::Mat out;
  soft.copyTo(out, keep);
  return out;
}

cv::Mat features(const cv::Mat& bgr, int file, int rank) {
  cv::Mat hsv;
  cv::cvtColor(window(bgr, file, rank), hsv, cv::COLOR_BGR2HSV);
  const cv::Mat m = piece_mask(hsv);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  cv::Mat v;
  ch[2].convertTo(v, CV_32F, 1 / 255.0);
  v = v.mul(m);
  cv::Mat row(1, 2 * kSmall * kSmall + kCells * kCells * kBins + 4, CV_32F, cv::Scalar(0));
  cv::Mat small;
  cv::resize(m, small, cv::Size(kSmall, kSmall), 0, 0, cv::INTER_AREA);
  small.reshape(1, 1).copyTo(row.colRange(0, kSmall * kSmall));
  cv::resize(v, small, cv::Size(kSmall, kSmall), 0, 0, cv::INTER_AREA);
  small.reshape(1, 1).copyTo(row.colRange(kSmall * kSmall, 2 * kSmall * kSmall));
  cv::Mat gx, gy;
  cv::Sobel(v, gx, CV_32F, 1, 0);
  cv::Sobel(v, gy, CV_32F, 0, 1);
  float* h = row.ptr<float>(0) + static_cast<std::ptrdiff_t>(2 * kSmall * kSmall);
  const int cell = kWindow / kCells;
  for (int y = 0; y < kWindow; ++y) {
    for (int x = 0; x < kWindow; ++x) {
      const float dx = gx.at<float>(y, x), dy = gy.at<float>(y, x);
      double a = std::atan2(dy, dx);
      if (a < 0) a += M_PI;
      const int bin = std::min(kBins - 1, static_cast<int>(a / M_PI * kBins));
      h[((y / cell) * kCells + x / cell) * kBins + bin] += std::hypot(dx, dy);
    }
  }
  cv::Mat hist = row.colRange(2 * kSmall * kSmall, 2 * kSmall * kSmall + kCells * kCells * kBins);
  const double n = cv::norm(hist);
  if (n > 1e-6) hist *= 1.0 / n;
  // The mask's size and shape: area, extent along and across the lean (second moments).
  const cv::Moments mo = cv::moments(m);
  float* shape = row.ptr<float>(0) + row.cols - 4;
  const double area = mo.m00 / (kWindow * kWindow);
  shape[0] = static_cast<float>(4 * area);
  if (mo.m00 > 1) {
    shape[1] = static_cast<float>(4 * std::sqrt(mo.mu02 / mo.m00) / kWindow);
    shape[2] = static_cast<float>(4 * std::sqrt(mo.mu20 / mo.m00) / kWindow);
    shape[3] = static_cast<float>(4 * (mo.m01 / mo.m00) / kWindow);
  }
  return row;
}

struct Rows {
  cv::Mat x;
  std::vector<int> type;
  std::vector<int> image, square;
};

void add_image(const RealImage& im, int index, Rows* rows) {
  const cv::Mat bgr = cv::imread(im.path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("cannot read " + im.path);
  for (int i = 0; i < 64; ++i) {
    const auto& p = im.pieces[static_cast<size_t>(i)];
    if (!p) continue;
    rows->x.push_back(features(bgr, i & 7, i >> 3));
    rows->type.push_back(static_cast<int>(p->type));
    rows->image.push_back(index);
    rows->square.push_back(i);
  }
}

// The swap kinds of RealTypesResult: 0 knight-bishop, 1 king-rook, 2 queen-king; -1 other.
int swap_kind(PieceType a, PieceType b) {
  const auto is = [&](PieceType x, PieceType y) { return (a == x && b == y) || (a == y && b == x); };
  if (is(PieceType::kKnight, PieceType::kBishop)) return 0;
  if (is(PieceType::kKing, PieceType::kRook)) return 1;
  if (is(PieceType::kQueen, PieceType::kKing)) return 2;
  return -1;
}

}  // namespace

RealTypesResult run_real_types(const RealDataset& set, const RealTypesOptions& options) {
  Rows train, test;
  for (size_t i = 0; i < set.images.size(); ++i) {
    const RealImage& im = set.images[i];
    add_image(im, static_cast<int>(i), im.position < options.first_test_position ? &train : &test);
  }
  RealTypesResult r;
  r.train_squares = train.x.rows;
  r.test_squares = test.x.rows;
  if (train.x.rows == 0 || test.x.rows == 0) return r;
  const cv::PCA pca(train.x, cv::Mat(), cv::PCA::DATA_AS_ROW, kPcaDims);
  const cv::Mat ptrain = pca.project(train.x), ptest = pca.project(test.x);
  cv::Mat responses(static_cast<int>(train.type.size()), 1, CV_32F);
  for (size_t i = 0; i < train.type.size(); ++i) responses.at<float>(static_cast<int>(i)) = static_cast<float>(train.type[i]);
  auto knn = cv::ml::KNearest::create();
  knn->train(ptrain, cv::ml::ROW_SAMPLE, responses);
  cv::Mat result, neighbours, dist;
  const int k = options.neighbours;
  knn->findNearest(ptest, k, result, neighbours, dist);

  // Votes per test square and type; the read type is the most voted.
  std::vector<std::array<int, 6>> votes(static_cast<size_t>(test.x.rows));
  for (int i = 0; i < test.x.rows; ++i) {
    auto& v = votes[static_cast<size_t>(i)];
    v.fill(0);
    for (int j = 0; j < k; ++j) ++v[static_cast<size_t>(std::lround(neighbours.at<float>(i, j)))];
    const int read = static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
    const int truth = test.type[static_cast<size_t>(i)];
    ++r.confusion[static_cast<size_t>(truth)][static_cast<size_t>(read)];
    r.right += read == truth ? 1 : 0;
    if (truth != static_cast<int>(PieceType::kPawn)) {
      ++r.pieces;
      r.pieces_right += read == truth ? 1 : 0;
    }
  }

  // The order check per test photo and colour.
  std::vector<int> images = test.image;
  images.erase(std::unique(images.begin(), images.end()), images.end());
  r.test_images = static_cast<int>(images.size());
  for (int image : images) {
    for (board::Color colour : {board::Color::kWhite, board::Color::kBlack}) {
      ArrangementCosts costs;
      std::vector<PieceType> expected;
      for (int i = 0; i < test.x.rows; ++i) {
        if (test.image[static_cast<size_t>(i)] != image) continue;
        const auto& p = set.images[static_cast<size_t>(image)].pieces[static_cast<size_t>(test.square[static_cast<size_t>(i)])];
        if (p->color != colour || p->type == PieceType::kPawn) continue;
        ArrangementCosts::Term t{{static_cast<int>(expected.size())}, std::vector<double>(6)};
        for (size_t ty = 0; ty < 6; ++ty) {
          t.table[ty] = -std::log((votes[static_cast<size_t>(i)][ty] + 0.5) / (k + 3.0));
        }
        costs.terms.push_back(std::move(t));
        expected.push_back(p->type);
      }
      if (expected.size() < 2) continue;
      // The best order does not depend on which order was printed: one search per photo.
      const ArrangementFit fit = fit_arrangement(costs, expected);
      ++r.orders;
      r.orders_accepted += fit.margin() <= options.refuse_margin ? 1 : 0;
      for (size_t a = 0; a < expected.size(); ++a) {
        for (size_t b = a + 1; b < expected.size(); ++b) {
          const int kind = swap_kind(expected[a], expected[b]);
          if (kind < 0) continue;
          std::vector<PieceType> printed = expected;
          std::swap(printed[a], printed[b]);
          ++r.swaps;
          ++r.swaps_by_kind[static_cast<size_t>(kind)];
          const bool refused = costs.cost(printed) - fit.best_cost > options.refuse_margin;
          r.swaps_refused += refused ? 1 : 0;
          r.refused_by_kind[static_cast<size_t>(kind)] += refused ? 1 : 0;
        }
      }
    }
  }
  return r;
}

}  // namespace chessarm::vision
