#include "eval/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "eval/number_text.hpp"
#include "eval/real_tables.hpp"
#include "nav/gnuplot.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

/// Labels go into the data file only, quoted for gnuplot's data reader.
std::string data_label(const std::string& s) {
  std::string q = "\"";
  for (char c : s)
    if (c != '"' && c != '\n' && c != '\\') q += c;
  return q + "\"";
}

/// Columns: x, mean, sd, rms, p95, label (categorical settings are placed at 0, 1, 2 ...).
std::string error_data(const ExperimentStats& e, bool axis) {
  std::string text;
  for (std::size_t i = 0; i < e.settings.size(); ++i) {
    const SettingStats& s = e.settings[i];
    const ErrorStats& st = axis ? s.axis_deg : s.centre_mm;
    text += number_text(e.categorical ? double(i) : s.x) + " " + number_text(st.mean) + " " +
            number_text(st.sd) + " " + number_text(st.rms) + " " + number_text(st.p95) + " " +
            data_label(s.setting) + "\n";
  }
  return text;
}

std::string rate_data(const ExperimentStats& e) {
  std::string text;
  for (std::size_t i = 0; i < e.settings.size(); ++i) {
    const SettingStats& s = e.settings[i];
    text += number_text(e.categorical ? double(i) : s.x) + " " + number_text(s.recognition_rate) +
            " " + number_text(s.false_pose_rate) + " " + data_label(s.setting) + "\n";
  }
  return text;
}

/// Text built into tofnav (axis labels, requirement names) as a gnuplot string: no quote or
/// backslash. The settings' labels, the only text from a plan file, stay in the data files.
std::string script_text(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    if (c != '\'' && c != '\\' && c != '\n') q += c;
  return q + "'";
}

/// The colour of requirement `i`'s lines, the same on every plot (and for its + and - line).
std::string requirement_colour(std::size_t i) {
  static const char* colours[] = {"#d95f02", "#1b6fd1", "#7a7a7a"};
  return std::string(" lc rgb '") + colours[std::min<std::size_t>(i, 2)] + "'";
}

std::string header(bool svg, const std::string& output, const ExperimentStats& e) {
  const bool categorical = e.categorical;
  std::string s = svg ? "set terminal svg size 760,540 dynamic font 'sans,14'\n"
                      : "set terminal pngcairo size 760,480 font 'sans,10'\n";
  s += "set output '" + output + "'\nset grid\nset key below\n";
  if (categorical) {
    s += "set offsets 0.3,0.3,0,0\nset xtics rotate by 30 right\n";
  } else if (!e.settings.empty()) {
    // 6 % of the span either side (an axis offset in units would show -10 % occlusion).
    double lo = e.settings.front().x, hi = lo;
    for (const SettingStats& st : e.settings) lo = std::min(lo, st.x), hi = std::max(hi, st.x);
    const double pad = hi > lo ? 0.06 * (hi - lo) : 1.0;
    s += "set xrange [" + number_text(lo - pad) + ":" + number_text(hi + pad) + "]\n";
  }
  s += "set xlabel " + script_text(e.x_label) + "\n";
  return s;
}

/// Settings that are names are not joined by lines (no order between them).
std::string series_style(const ExperimentStats& e) {
  return e.categorical ? " with points" : " with linespoints";
}

std::string error_script(const ExperimentStats& e, bool axis, bool svg, const PlotOptions& o,
                         const std::string& output) {
  std::string s = header(svg, output, e);
  s += axis ? "set ylabel 'cup axis error (deg)'\n" : "set ylabel 'cup centre error (mm)'\n";
  double top = 0;
  for (const SettingStats& st : e.settings) {
    const ErrorStats& v = axis ? st.axis_deg : st.centre_mm;
    top = std::max({top, v.p95, v.rms, v.mean + v.sd});
  }
  for (const Requirement& r : o.requirements) top = std::max(top, axis ? r.axis_deg : r.centre_mm);
  s += "set yrange [0:" + number_text(1.15 * top + 1e-9) + "]\n";
  const std::string x = e.categorical ? "1:2:3:xtic(6)" : "1:2:3";
  const std::string style = series_style(e);
  std::string plot = "plot 'data.txt' using " + x + " with yerrorbars lw 2 title 'mean +- SD', " +
                     "'' using 1:4" + style + " lw 2 title 'RMS', " + "'' using 1:5" + style +
                     " lw 2 dt 2 title 'p95'";
  for (std::size_t i = 0; i < o.requirements.size(); ++i) {
    const double bound = axis ? o.requirements[i].axis_deg : o.requirements[i].centre_mm;
    plot += ", " + number_text(bound) + " with lines lw 3 dt 2" + requirement_colour(i) +
            " title " + script_text("requirement: " + o.requirements[i].name);
  }
  return s + plot + "\n";
}

std::string rate_script(const ExperimentStats& e, bool svg, const std::string& output) {
  std::string s = header(svg, output, e);
  s += "set ylabel 'rate'\nset yrange [0:1.05]\n";
  const std::string x = e.categorical ? "1:2:xtic(4)" : "1:2";
  const std::string style = series_style(e);
  return s + "plot 'data.txt' using " + x + style +
         " lw 2 ps 1.5 title 'recognition rate (correct poses / visible frames)', " +
         "'' using 1:3" + style + " lw 2 ps 1.5 title 'false-pose rate (false / verified poses)'\n";
}

/// Columns: x (0, 1, ...), RI mean, RI SD, RA mean, RA SD, RI RMS, RA RMS, label, note.
std::string navigation_data(const ExperimentStats& e) {
  std::string text;
  int i = 0;
  for (const SettingStats& s : e.settings) {
    if (!s.navigation) continue;
    const NavigationStats& n = *s.navigation;
    if (n.finished == 0) {  // no final record: missing values, the label kept
      text += number_text(i++) + " NaN NaN NaN NaN NaN NaN " + data_label(s.setting) +
              " \"no final record\"\n";
      continue;
    }
    text += number_text(i++) + " " + number_text(n.inclination_deg.mean) + " " +
            number_text(n.inclination_deg.sd) + " " + number_text(n.anteversion_deg.mean) + " " +
            number_text(n.anteversion_deg.sd) + " " + number_text(n.rms_inclination_deg) + " " +
            number_text(n.rms_anteversion_deg) + " " + data_label(s.setting) + " \"\"\n";
  }
  return text;
}

/// Signed final errors per setting (mean +- SD over its seeds), the navigation phase's RMS,
/// and +- each requirement's angle bound.
std::string navigation_script(const ExperimentStats& e, bool svg, const PlotOptions& o,
                              const std::string& output) {
  ExperimentStats categorical = e;
  categorical.categorical = true;
  std::string s = header(svg, output, categorical);
  s += "set ylabel 'cup angle error (deg)'\n";
  double top = 0;
  for (const SettingStats& st : e.settings) {
    if (!st.navigation) continue;
    const NavigationStats& n = *st.navigation;
    top = std::max({top, std::abs(n.inclination_deg.mean) + n.inclination_deg.sd,
                    std::abs(n.anteversion_deg.mean) + n.anteversion_deg.sd, n.rms_inclination_deg,
                    n.rms_anteversion_deg});
  }
  for (const Requirement& r : o.requirements) top = std::max(top, r.axis_deg);
  s += "set yrange [" + number_text(-1.15 * top - 1e-9) + ":" + number_text(1.15 * top + 1e-9) +
       "]\n";
  std::string plot =
      "plot 'data.txt' using 1:6:xtic(8) with points pt 6 ps 1.5 title "
      "'navigation RMS, inclination', "
      "'' using ($1-0.1):2:3 with yerrorbars lw 2 title 'final inclination error (navigated - "
      "true), mean +- SD', "
      "'' using ($1+0.1):4:5 with yerrorbars lw 2 title 'final anteversion error (navigated - "
      "true), mean +- SD', "
      "'' using 1:7 with points pt 8 ps 1.5 title 'navigation RMS, anteversion'";
  plot += ", '' using 1:(0):9 with labels notitle";  // "no final record" where so
  for (std::size_t i = 0; i < o.requirements.size(); ++i) {
    const Requirement& r = o.requirements[i];
    const std::string line = " with lines lw 3 dt 2" + requirement_colour(i);
    plot += ", " + number_text(r.axis_deg) + line + " title " +
            script_text("requirement: " + r.name + " (+-)") + ", " + number_text(-r.axis_deg) +
            line + " notitle";
  }
  return s + plot + "\n";
}

Status plot_both(const std::string& data,
                 const std::function<std::string(bool, const std::string&)>& script,
                 const fs::path& stem, const PlotOptions& o) {
  for (bool svg : {false, true}) {
    nav::GnuplotJob job;
    job.program = o.gnuplot;
    job.output = svg ? "plot.svg" : "plot.png";
    job.files = {{"data.txt", data}};
    job.script = script(svg, job.output);
    if (Status s = nav::plot_png(job, stem.string() + (svg ? ".svg" : ".png")); !s) return s;
  }
  return ok_status();
}

}  // namespace

std::vector<std::string> plot_names(const ExperimentStats& e) {
  std::vector<std::string> names;
  for (const char* kind : {"-axis", "-centre", "-recognition", "-navigation"}) {
    if (std::string(kind) == "-navigation" && !e.navigation) continue;
    for (const char* ext : {".png", ".svg"}) names.push_back(e.name + kind + ext);
  }
  return names;
}

Status write_plots(const std::vector<ExperimentStats>& stats, const fs::path& out,
                   const PlotOptions& o) {
  for (const ExperimentStats& e : stats) {
    if (is_real_experiment(e)) continue;  // a table of datasets: nothing to plot
    for (bool axis : {true, false}) {
      const auto script = [&](bool svg, const std::string& output) {
        return error_script(e, axis, svg, o, output);
      };
      const fs::path stem = out / (e.name + (axis ? "-axis" : "-centre"));
      if (Status s = plot_both(error_data(e, axis), script, stem, o); !s) return s;
    }
    const auto script = [&](bool svg, const std::string& output) {
      return rate_script(e, svg, output);
    };
    if (Status s = plot_both(rate_data(e), script, out / (e.name + "-recognition"), o); !s)
      return s;
    if (!e.navigation) continue;
    const auto nav_script = [&](bool svg, const std::string& output) {
      return navigation_script(e, svg, o, output);
    };
    if (Status s = plot_both(navigation_data(e), nav_script, out / (e.name + "-navigation"), o); !s)
      return s;
  }
  return ok_status();
}

}  // namespace tofnav::eval
