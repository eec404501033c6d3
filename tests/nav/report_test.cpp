#include "nav/report.hpp"
#include "nav/gnuplot.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nav/journal_writer_poses.hpp"
#include "support/data.hpp"

namespace tofnav::nav {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SessionRecord finished_session(const fs::path& db) {
  Result<Session> s = Session::create(db, writer::setup(), "report <test> & co");
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(s->check_tools(writer::tools()).ok());
  EXPECT_TRUE(s->register_pelvis(writer::registration()).ok());
  EXPECT_TRUE(s->start_navigation().ok());
  for (int f = 0; f < 120; ++f)
    EXPECT_TRUE(s->navigate(writer::frame(f, 120), writer::extras(f)).ok());
  EXPECT_TRUE(s->record_final().ok());
  return *s->record();
}

TEST(Report, SelfContainedHtmlWithTheFinalAnglesAndEmbeddedPlots) {
  const fs::path dir = tofnav::test::scratch_dir("report");
  const SessionRecord rec = finished_session(dir / "s.db");
  const Result<ReportOutput> out = write_report(rec, dir / "html");
  ASSERT_TRUE(out.ok()) << out.error();
  ASSERT_TRUE(out->plots_ok) << out->note << " (is gnuplot-nox installed?)";
  EXPECT_EQ(out->plots.size(), 3u);
  const std::string html = slurp(out->html);
  char ri[32];
  std::snprintf(ri, sizeof ri, "RI %.1f&deg;", degrees(writer::inclination(119)));
  EXPECT_NE(html.find(ri), std::string::npos) << ri;
  EXPECT_NE(html.find("inside the Lewinnek safe zone"), std::string::npos);
  EXPECT_NE(html.find("report &lt;test&gt; &amp; co"), std::string::npos);  // escaped
  EXPECT_EQ(html.find("<test>"), std::string::npos);
  std::size_t images = 0;
  for (std::size_t at = 0; (at = html.find("data:image/png;base64,iVBOR", at)) != std::string::npos;
       ++at)
    ++images;
  EXPECT_EQ(images, 3u);
  EXPECT_EQ(html.find("src=\"lewinnek.png\""), std::string::npos);  // nothing links outside
  EXPECT_NE(html.find("navigation error RI (RMS / max)"), std::string::npos);
  EXPECT_NE(html.find("inter-ASIS distance"), std::string::npos);
}

TEST(Report, WithoutGnuplotTheReportStillRendersWithANote) {
  const fs::path dir = tofnav::test::scratch_dir("report");
  const SessionRecord rec = finished_session(dir / "s.db");
  ReportOptions options;
  options.gnuplot = (dir / "no-such-gnuplot").string();
  const Result<ReportOutput> out = write_report(rec, dir / "html", options);
  ASSERT_TRUE(out.ok()) << out.error();
  EXPECT_FALSE(out->plots_ok);
  EXPECT_NE(out->note.find("no-such-gnuplot"), std::string::npos) << out->note;
  const std::string html = slurp(out->html);
  EXPECT_NE(html.find("Plots are not available"), std::string::npos);
  EXPECT_NE(html.find("RI "), std::string::npos);
  EXPECT_EQ(html.find("data:image/png"), std::string::npos);
}

// Issue 21: the report folder's name (it comes from the recording's folder) reached gnuplot's
// script in single quotes, so a quote in it ended the string and the rest ran as gnuplot
// commands, `system` included.
TEST(Report, AFolderNameWithGnuplotCommandsRunsNothingAndStillPlots) {
  const fs::path dir = tofnav::test::scratch_dir("report");
  const SessionRecord rec = finished_session(dir / "s.db");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);  // gnuplot's `system` runs in its working folder: look there too
  const fs::path hostile = dir / "x'; system \"touch owned\"; print '";
  const Result<ReportOutput> out = write_report(rec, hostile);
  fs::current_path(cwd);
  ASSERT_TRUE(out.ok()) << out.error();
  EXPECT_TRUE(out->plots_ok) << out->note;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir))
    EXPECT_NE(e.path().filename(), "owned") << e.path();
  for (const char* png : {"lewinnek.png", "angles.png", "tracking.png"})
    EXPECT_GT(fs::file_size(hostile / png), 1000u) << png;
}

// calibrate's --plot: the PNG's name is the user's; it never reaches the script.
TEST(Gnuplot, APlotNameWithGnuplotCommandsRunsNothingAndStillPlots) {
  const fs::path dir = tofnav::test::scratch_dir("gnuplot");
  GnuplotJob job;
  job.files = {{"line.dat", "0 0\n1 2\n2 1\n"}};
  job.script = "set terminal pngcairo size 300,200\nset output 'plot.png'\nplot 'line.dat' w l\n";
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const fs::path png = dir / "x'; system \"touch owned\"; print '.png";
  const Status s = plot_png(job, png);
  fs::current_path(cwd);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_GT(fs::file_size(png), 500u);
  std::size_t entries = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_NE(e.path().filename(), "owned") << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 1u);  // the plot only: the work folder is gone
}

TEST(Gnuplot, AGnuplotThatHangsIsKilledAfterItsTimeout) {
  const fs::path dir = tofnav::test::scratch_dir("gnuplot");
  const fs::path fake = dir / "slow-gnuplot";
  std::ofstream(fake) << "#!/bin/sh\nexec sleep 600\n";
  fs::permissions(fake, fs::perms::owner_all);
  GnuplotJob job;
  job.program = fake.string();
  job.timeout_s = 0.2;
  const Status s = plot_png(job, dir / "p.png");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("gnuplot stopped after"), std::string::npos) << s.error();
  EXPECT_FALSE(fs::exists(dir / "p.png"));
}

// Issue 22: the report was written before the session was marked finished, so every report
// said "not finished"; its events had no time or frame and showed raw JSON; its two tracking
// plots had time axes of their own.
TEST(Report, AFinishedSessionsReportSaysFinishedAndItsEventsHaveTimeFrameAndReadableDetail) {
  const fs::path dir = tofnav::test::scratch_dir("report");
  Result<Session> s = Session::create(dir / "s.db", writer::setup(), "report test");
  ASSERT_TRUE(s.ok()) << s.error();
  s->at_frame(3, 1099.0);
  ASSERT_TRUE(s->check_tools(writer::tools()).ok());
  s->at_frame(7, 1231.0);
  ASSERT_TRUE(s->register_pelvis(writer::registration()).ok());
  ASSERT_TRUE(s->start_navigation().ok());
  for (int f = 10; f < 130; ++f) {
    const NavigationFrame frame = writer::frame(f, 130);
    s->at_frame(f, frame.t_ms);
    ASSERT_TRUE(s->navigate(frame, writer::extras(f)).ok());
  }
  ASSERT_TRUE(s->record_final().ok());
  const Result<ReportOutput> out = s->finish(dir / "html");
  ASSERT_TRUE(out.ok()) << out.error();
  const Result<SessionRecord> rec = s->record();
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(rec->info.finished_utc.has_value());
  const std::string html = slurp(out->html);
  EXPECT_EQ(html.find("not finished"), std::string::npos);
  EXPECT_NE(html.find("finished " + *rec->info.finished_utc), std::string::npos)
      << "the journal's own finishing time";

  // Every event row has its time (s) and frame; tools_checked at frame 3, 1.099 s.
  const std::size_t events = html.find("<h2>Events</h2>");
  ASSERT_NE(events, std::string::npos);
  const std::string table = html.substr(events);
  EXPECT_NE(table.find("<td>1.10</td><td>3</td><td>tools_checked</td>"), std::string::npos);
  EXPECT_NE(table.find("<td>7</td><td>registration</td>"), std::string::npos);
  EXPECT_EQ(table.find("<td></td>"), std::string::npos) << "an empty cell";
  // Only session_created, journaled before the first frame, has none.
  std::size_t no_frame = 0;
  for (std::size_t at = 0;
       (at = table.find("<td>&ndash;</td><td>&ndash;</td>", at)) != std::string::npos; ++at)
    ++no_frame;
  EXPECT_EQ(no_frame, 1u);
  EXPECT_NE(table.find("<td>&ndash;</td><td>&ndash;</td><td>session_created"), std::string::npos);
  // Detail as "key: value", never JSON text (quotes escaped as &quot; or braces).
  EXPECT_EQ(table.find("&quot;"), std::string::npos);
  EXPECT_EQ(table.find("{"), std::string::npos);
  EXPECT_NE(table.find(": "), std::string::npos);

  // One time axis: the angle plot and both tracking plots end at the session's last frame.
  std::ifstream gp(dir / "html" / "plot-data" / "plots.gp");
  std::vector<std::string> ranges;
  bool after_lewinnek = false;  // whose x axis is the inclination
  for (std::string line; std::getline(gp, line);) {
    after_lewinnek = after_lewinnek || line == "set output 'angles.png'";
    if (after_lewinnek && line.rfind("set xrange [0:", 0) == 0) ranges.push_back(line);
  }
  ASSERT_EQ(ranges.size(), 2u);  // set once for the angles, once for both tracking plots
  EXPECT_EQ(ranges[0], ranges[1]);
  const double span_s = (writer::frame(129, 130).t_ms - writer::frame(10, 130).t_ms) / 1000;
  EXPECT_NEAR(std::stod(ranges[0].substr(14)), span_s, 1e-3) << ranges[0];
}

TEST(Report, AnUnwritableFolderIsAnError) {
  const fs::path dir = tofnav::test::scratch_dir("report");
  std::ofstream(dir / "file") << "x";
  const Result<ReportOutput> out = write_report(SessionRecord{}, dir / "file" / "sub");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().find("cannot create the report folder"), std::string::npos) << out.error();
}

}  // namespace
}  // namespace tofnav::nav
