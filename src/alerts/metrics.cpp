#include "oad2d/alerts/metrics.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "oad2d/core/error.hpp"

namespace oad2d::alerts {
namespace {

bool valid_metric_name(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':')) return false;
  return true;
}

std::string number_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

void Metric::add(double v) {
  double cur = value_.load(std::memory_order_relaxed);
  while (!value_.compare_exchange_weak(cur, cur + v, std::memory_order_relaxed)) {
  }
}

void Metric::set(double v) { value_.store(v, std::memory_order_relaxed); }

std::string prometheus_labels(const Labels& labels) {
  if (labels.empty()) return "";
  std::string out = "{";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i) out += ',';
    out += labels[i].first + "=\"";
    for (char c : labels[i].second) {
      if (c == '\\') out += "\\\\";
      else if (c == '"') out += "\\\"";
      else if (c == '\n') out += "\\n";
      else out += c;
    }
    out += '"';
  }
  return out + "}";
}

Metric& Metrics::get(const std::string& name, const std::string& help, const std::string& type, const Labels& labels) {
  if (!valid_metric_name(name)) throw Error("metrics: invalid metric name '" + name + "'");
  for (const auto& [k, v] : labels)
    if (!valid_metric_name(k) || k.find(':') != std::string::npos) throw Error("metrics: invalid label name '" + k + "'");
  std::lock_guard<std::mutex> lock(mutex_);
  Family& f = families_[name];
  if (f.type.empty()) {
    f.type = type;
    f.help = help;
  }
  auto& slot = f.series[prometheus_labels(labels)];
  if (!slot) slot = std::make_unique<Metric>();
  return *slot;
}

Metric& Metrics::counter(const std::string& name, const std::string& help, const Labels& labels) {
  return get(name, help, "counter", labels);
}

Metric& Metrics::gauge(const std::string& name, const std::string& help, const Labels& labels) {
  return get(name, help, "gauge", labels);
}

double Metrics::value(const std::string& name, const Labels& labels) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto f = families_.find(name);
  if (f == families_.end()) return std::numeric_limits<double>::quiet_NaN();
  auto s = f->second.series.find(prometheus_labels(labels));
  return s == f->second.series.end() ? std::numeric_limits<double>::quiet_NaN() : s->second->value();
}

std::string Metrics::prometheus_text() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out;
  for (const auto& [name, f] : families_) {
    std::string help;
    for (char c : f.help) help += c == '\n' ? std::string("\\n") : c == '\\' ? std::string("\\\\") : std::string(1, c);
    out += "# HELP " + name + " " + help + "\n# TYPE " + name + " " + f.type + "\n";
    for (const auto& [labels, metric] : f.series) out += name + labels + " " + number_text(metric->value()) + "\n";
  }
  return out;
}

}  // namespace oad2d::alerts
