// TF-IDF + multinomial logistic regression (contract in text_classifier.hpp).
#include "oad2d/detect/text_classifier.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"

namespace oad2d::detect {

namespace {

using Sparse = std::vector<std::pair<int, double>>;

void softmax_inplace(std::vector<double>& z) {
  const double m = *std::max_element(z.begin(), z.end());
  double s = 0;
  for (double& v : z) s += (v = std::exp(v - m));
  for (double& v : z) v /= s;
}

// Mean cross-entropy of logits/T against the true classes.
double nll_at(const std::vector<std::vector<double>>& logits, const std::vector<int>& y, double t) {
  double total = 0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    std::vector<double> z = logits[i];
    for (double& v : z) v /= t;
    const double m = *std::max_element(z.begin(), z.end());
    double s = 0;
    for (double v : z) s += std::exp(v - m);
    total += -(z[y[i]] - m - std::log(s));
  }
  return total / static_cast<double>(std::max<std::size_t>(1, logits.size()));
}

}  // namespace

nlohmann::json TextClassifierConfig::to_json() const {
  return {{"min_df", min_df}, {"max_features", max_features}, {"l2", l2}, {"epochs", epochs}};
}

TextClassifierConfig TextClassifierConfig::from_json(const nlohmann::json& j) {
  TextClassifierConfig c;
  c.min_df = j.value("min_df", c.min_df);
  c.max_features = j.value("max_features", c.max_features);
  c.l2 = j.value("l2", c.l2);
  c.epochs = j.value("epochs", c.epochs);
  return c;
}

std::vector<std::string> text_terms(const std::string& text) {
  std::vector<std::string> words;
  std::string cur;
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '\'') {
      cur.push_back(static_cast<char>(std::tolower(c)));
    } else if (!cur.empty()) {
      words.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) words.push_back(cur);
  std::vector<std::string> terms = words;
  for (std::size_t i = 0; i + 1 < words.size(); ++i) terms.push_back(words[i] + " " + words[i + 1]);
  return terms;
}

Sparse TextClassifier::vectorize(const std::string& text) const {
  // vocab_ is sorted, so a binary search finds a term's column.
  std::map<int, double> counts;
  for (const auto& t : text_terms(text)) {
    const auto it = std::lower_bound(vocab_.begin(), vocab_.end(), t);
    if (it != vocab_.end() && *it == t) counts[static_cast<int>(it - vocab_.begin())] += 1.0;
  }
  Sparse x(counts.begin(), counts.end());
  double norm = 0;
  for (auto& [i, v] : x) {
    v *= idf_[i];
    norm += v * v;
  }
  norm = std::sqrt(norm);
  if (norm > 0)
    for (auto& p : x) p.second /= norm;
  return x;
}

std::vector<double> TextClassifier::logits(const Sparse& x) const {
  const std::size_t c = classes_.size(), f = vocab_.size();
  std::vector<double> z(bias_);
  for (std::size_t k = 0; k < c; ++k)
    for (const auto& [i, v] : x) z[k] += weights_[k * f + i] * v;
  return z;
}

TextClassifier TextClassifier::train(const std::vector<std::string>& texts, const std::vector<std::string>& labels,
                                     const std::vector<std::string>& classes, const TextClassifierConfig& config,
                                     const std::vector<std::string>& calib_texts,
                                     const std::vector<std::string>& calib_labels) {
  if (texts.size() != labels.size()) throw UsageError("text classifier: texts and labels differ in number");
  if (calib_texts.size() != calib_labels.size())
    throw UsageError("text classifier: calibration texts and labels differ in number");
  if (texts.empty()) throw UsageError("text classifier: no training documents");
  if (classes.empty()) throw UsageError("text classifier: no classes");
  auto class_index = [&](const std::string& l) {
    const auto it = std::find(classes.begin(), classes.end(), l);
    if (it == classes.end()) throw UsageError("text classifier: label '" + l + "' is not a class");
    return static_cast<int>(it - classes.begin());
  };

  TextClassifier m;
  m.config_ = config;
  m.classes_ = classes;
  // Document frequencies.
  std::unordered_map<std::string, int> df;
  for (const auto& t : texts) {
    auto terms = text_terms(t);
    std::sort(terms.begin(), terms.end());
    terms.erase(std::unique(terms.begin(), terms.end()), terms.end());
    for (const auto& term : terms) ++df[term];
  }
  std::vector<std::pair<std::string, int>> kept;
  for (const auto& [term, n] : df)
    if (n >= config.min_df) kept.emplace_back(term, n);
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  if (config.max_features > 0 && kept.size() > static_cast<std::size_t>(config.max_features))
    kept.resize(static_cast<std::size_t>(config.max_features));
  std::sort(kept.begin(), kept.end());
  const double n_docs = static_cast<double>(texts.size());
  for (const auto& [term, n] : kept) {
    m.vocab_.push_back(term);
    // Rounded to float here and below: the model file stores floats, so the model in memory
    // after training is exactly the one that reloads.
    m.idf_.push_back(static_cast<float>(std::log((1.0 + n_docs) / (1.0 + n)) + 1.0));
  }
  const std::size_t C = classes.size(), F = m.vocab_.size(), N = texts.size();
  std::vector<Sparse> X(N);
  std::vector<int> y(N);
  std::vector<int> class_count(C, 0);
  for (std::size_t i = 0; i < N; ++i) {
    X[i] = m.vectorize(texts[i]);
    y[i] = class_index(labels[i]);
    ++class_count[y[i]];
  }
  m.weights_.assign(C * F, 0.0);
  m.bias_.assign(C, 0.0);

  // Nesterov accelerated gradient on the convex objective; |x| ≤ 1 bounds the Hessian of the
  // softmax cross-entropy by 1/2 (per coordinate block), so 1/(1/2 + l2) is a safe step.
  const double step = 1.0 / (0.5 + config.l2);
  std::vector<double> w = m.weights_, b = m.bias_, w_prev = w, b_prev = b;
  std::vector<double> gw(C * F), gb(C);
  for (int epoch = 0; epoch < config.epochs; ++epoch) {
    const double mom = static_cast<double>(epoch) / (epoch + 3.0);
    // Look-ahead point.
    std::vector<double> yw(C * F), yb(C);
    for (std::size_t k = 0; k < C * F; ++k) yw[k] = w[k] + mom * (w[k] - w_prev[k]);
    for (std::size_t k = 0; k < C; ++k) yb[k] = b[k] + mom * (b[k] - b_prev[k]);
    std::fill(gw.begin(), gw.end(), 0.0);
    std::fill(gb.begin(), gb.end(), 0.0);
    std::vector<double> z(C);
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t k = 0; k < C; ++k) {
        double s = yb[k];
        for (const auto& [j, v] : X[i]) s += yw[k * F + j] * v;
        z[k] = s;
      }
      softmax_inplace(z);
      z[y[i]] -= 1.0;
      for (std::size_t k = 0; k < C; ++k) {
        gb[k] += z[k];
        for (const auto& [j, v] : X[i]) gw[k * F + j] += z[k] * v;
      }
    }
    w_prev = w;
    b_prev = b;
    for (std::size_t k = 0; k < C * F; ++k) w[k] = yw[k] - step * (gw[k] / N + config.l2 * yw[k]);
    for (std::size_t k = 0; k < C; ++k) b[k] = yb[k] - step * (gb[k] / N);
  }
  for (auto& v : w) v = static_cast<float>(v);
  for (auto& v : b) v = static_cast<float>(v);
  m.weights_ = w;
  m.bias_ = b;
  // A class never seen would otherwise sit at the learned average; keep it out of reach.
  for (std::size_t k = 0; k < C; ++k)
    if (class_count[k] == 0) m.bias_[k] = -30.0f;

  if (!calib_texts.empty()) {
    std::vector<std::vector<double>> zl;
    std::vector<int> yc;
    for (std::size_t i = 0; i < calib_texts.size(); ++i) {
      zl.push_back(m.logits(m.vectorize(calib_texts[i])));
      yc.push_back(class_index(calib_labels[i]));
    }
    double lo = -3, hi = 3;
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int it = 0; it < 60; ++it) {
      const double a = hi - g * (hi - lo), c = lo + g * (hi - lo);
      if (nll_at(zl, yc, std::exp(a)) < nll_at(zl, yc, std::exp(c)))
        hi = c;
      else
        lo = a;
    }
    m.temperature_ = std::exp((lo + hi) / 2);
  }
  return m;
}

std::vector<double> TextClassifier::predict_proba(const std::string& text) const {
  if (classes_.empty()) throw Error("text classifier: not trained");
  auto z = logits(vectorize(text));
  for (double& v : z) v /= temperature_;
  softmax_inplace(z);
  return z;
}

std::string TextClassifier::predict(const std::string& text) const {
  const auto p = predict_proba(text);
  return classes_[static_cast<std::size_t>(std::max_element(p.begin(), p.end()) - p.begin())];
}

nlohmann::json TextClassifier::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  const std::size_t F = vocab_.size();
  for (std::size_t k = 0; k < classes_.size(); ++k) {
    // Stored as float: the few-MB budget of models/ matters more than the last digits, and
    // the float values round-trip exactly through JSON.
    std::vector<float> r(weights_.begin() + static_cast<std::ptrdiff_t>(k * F),
                         weights_.begin() + static_cast<std::ptrdiff_t>((k + 1) * F));
    rows.push_back(r);
  }
  std::vector<float> idf(idf_.begin(), idf_.end()), bias(bias_.begin(), bias_.end());
  return {{"format", "oad2d-text-classifier"}, {"version", 1},     {"config", config_.to_json()},
          {"classes", classes_},               {"vocabulary", vocab_}, {"idf", idf},
          {"weights", rows},                   {"bias", bias},     {"temperature", temperature_}};
}

TextClassifier TextClassifier::from_json(const nlohmann::json& j, const std::string& name) {
  try {
    if (j.value("format", "") != "oad2d-text-classifier")
      throw InputError(name, "not an oad2d text classifier (format field)");
    if (j.value("version", 0) != 1) throw InputError(name, "unsupported text classifier version");
    TextClassifier m;
    m.config_ = TextClassifierConfig::from_json(j.at("config"));
    m.classes_ = j.at("classes").get<std::vector<std::string>>();
    m.vocab_ = j.at("vocabulary").get<std::vector<std::string>>();
    for (float v : j.at("idf").get<std::vector<float>>()) m.idf_.push_back(v);
    for (float v : j.at("bias").get<std::vector<float>>()) m.bias_.push_back(v);
    m.temperature_ = j.at("temperature").get<double>();
    const auto& rows = j.at("weights");
    if (rows.size() != m.classes_.size() || m.bias_.size() != m.classes_.size() ||
        m.idf_.size() != m.vocab_.size() || !std::is_sorted(m.vocab_.begin(), m.vocab_.end()) ||
        !(m.temperature_ > 0))
      throw InputError(name, "inconsistent text classifier (sizes, order or temperature)");
    for (const auto& r : rows) {
      const auto v = r.get<std::vector<float>>();
      if (v.size() != m.vocab_.size()) throw InputError(name, "weight row of the wrong length");
      m.weights_.insert(m.weights_.end(), v.begin(), v.end());
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name, std::string("malformed text classifier: ") + e.what());
  }
}

void TextClassifier::save(const std::string& path) const { write_file_atomic(path, to_json().dump() + "\n"); }

TextClassifier TextClassifier::load(const std::string& path) {
  const std::string text = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
  return from_json(j, path);
}

}  // namespace oad2d::detect
