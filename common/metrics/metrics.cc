#include "common/metrics/metrics.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace bpmcal::metrics {

Histogram::Histogram(std::vector<double> upper_bounds)
    : bounds_(std::move(upper_bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::Observe(double value) {
  if (std::isnan(value)) return;
  const size_t i = std::lower_bound(bounds_.begin(), bounds_.end(), value) - bounds_.begin();
  std::lock_guard<std::mutex> lock(mu_);
  ++counts_[i];
  ++count_;
  sum_ += value;
}

Histogram::Snapshot Histogram::Read() const {
  Snapshot s;
  s.upper_bounds = bounds_;
  std::lock_guard<std::mutex> lock(mu_);
  uint64_t running = 0;
  for (size_t i = 0; i < bounds_.size(); ++i) {
    running += counts_[i];
    s.cumulative.push_back(running);
  }
  s.count = count_;
  s.sum = sum_;
  return s;
}

std::vector<double> LatencyBoundsSeconds() {
  return {1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3, 0.01, 0.025, 0.05,
          0.1,  0.25,   0.5,  1,    2.5,    5,    10,   30,    60};
}

std::string FormatValue(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : "NaN";
}

namespace {

// Label values: backslash, double quote and newline are escaped (exposition format 0.0.4).
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string LabelText(const Labels& labels) {
  if (labels.empty()) return "";
  std::string out = "{";
  for (size_t i = 0; i < labels.size(); ++i) {
    if (i) out += ',';
    out += labels[i].first + "=\"" + Escape(labels[i].second) + "\"";
  }
  return out + "}";
}

}  // namespace

void TextWriter::Family(const std::string& name, const std::string& type, const std::string& help) {
  // HELP text escapes only backslash and newline.
  std::string h;
  for (char c : help)
    h += c == '\n' ? std::string("\\n") : c == '\\' ? std::string("\\\\") : std::string(1, c);
  out_ += "# HELP " + name + " " + h + "\n# TYPE " + name + " " + type + "\n";
}

void TextWriter::Sample(const std::string& name, double value, const Labels& labels) {
  out_ += name + LabelText(labels) + " " + FormatValue(value) + "\n";
}

void TextWriter::HistogramSamples(const std::string& name, const Histogram::Snapshot& h,
                                  const Labels& labels) {
  for (size_t i = 0; i < h.upper_bounds.size(); ++i) {
    Labels l = labels;
    l.emplace_back("le", FormatValue(h.upper_bounds[i]));
    Sample(name + "_bucket", static_cast<double>(h.cumulative[i]), l);
  }
  Labels inf = labels;
  inf.emplace_back("le", "+Inf");
  Sample(name + "_bucket", static_cast<double>(h.count), inf);
  Sample(name + "_sum", h.sum, labels);
  Sample(name + "_count", static_cast<double>(h.count), labels);
}

void TextWriter::Counter(const std::string& name, const std::string& help, double value) {
  Family(name, "counter", help);
  Sample(name, value);
}

void TextWriter::Gauge(const std::string& name, const std::string& help, double value) {
  Family(name, "gauge", help);
  Sample(name, value);
}

}  // namespace bpmcal::metrics
