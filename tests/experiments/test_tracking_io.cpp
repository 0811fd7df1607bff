// The closed-loop time series' columns from the machine's task space and joints, and its values
// in file units (tracking_io.hpp), against the task space's own conversions.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/task_space.hpp"
#include "experiments/io/csv_read.hpp"
#include "experiments/io/tracking_io.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

// The columns follow the task space's coordinates and the joints: R^3 gives the translational
// machines' header, R^3 x SO(3) the pose's angles, the rotational errors and six forces.
TEST(TrackingSeries, TrackingHeaderFollowsTheTaskSpace) {
  EXPECT_EQ(
      tracking_csv_header(TaskSpace::translation(), 3),
      (std::vector<std::string>{"t", "xd_x", "xd_y", "xd_z", "x_x", "x_y", "x_z", "e_x", "e_y",
                                "e_z", "edot_x", "edot_y", "edot_z", "f1", "f2", "f3"}));
  const std::vector<std::string> h = tracking_csv_header(TaskSpace::r3_so3(), 6);
  ASSERT_EQ(h.size(), 1u + 4 * 6 + 6);
  EXPECT_EQ(h[4], "xd_roll");
  EXPECT_EQ(h[6], "xd_yaw");
  EXPECT_EQ(h[12], "x_yaw");
  EXPECT_EQ(h[13], "e_x");
  EXPECT_EQ(h[16], "e_rx");
  EXPECT_EQ(h[24], "edot_rz");
  EXPECT_EQ(h.back(), "f6");
}

// A run's samples with orientation as its CSV gives them: the poses' roll, pitch, yaw in deg
// (the ones the pose was made from), the errors in SI, six forces; read back by the CSV reader.
TEST(TrackingSeries, TimeSeriesWithOrientationInFileUnits) {
  const TaskSpace space = TaskSpace::r3_so3();
  SimulationResult r;
  TaskVector c(6), c_d(6);
  c << 0.01, -0.02, 0.39, 5.0, -4.0, 8.0;  // m, deg
  c_d << 0.0, 0.0, 0.4, 0.0, 30.0, -60.0;
  Sample s;
  s.t = 0.5;
  s.x = space.from_file(c);
  s.xd = space.from_file(c_d);
  s.e = space.difference(s.xd, s.x);
  s.edot = TaskVector::LinSpaced(6, 0.1, 0.6);
  s.f = JointVector::LinSpaced(6, 10.0, 60.0);
  r.samples.push_back(s);
  testing::TempDir tmp("tracking_io");
  const std::string csv = tmp.file("so3_run.csv");
  write_timeseries_csv(csv, r, space, 6);
  CsvReadOptions ro;
  ro.expect_header = tracking_csv_header(space, 6);
  const CsvTable tab = read_csv(csv, ro);
  ASSERT_EQ(tab.rows(), 1u);
  const char* const names[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  const char* const rates[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(tab.column(std::string("x_") + names[i])[0], c(i), 1e-12) << names[i];
    EXPECT_NEAR(tab.column(std::string("xd_") + names[i])[0], c_d(i), 1e-12) << names[i];
    EXPECT_EQ(tab.column(std::string("e_") + rates[i])[0], s.e(i)) << rates[i];
    EXPECT_EQ(tab.column(std::string("edot_") + rates[i])[0], s.edot(i)) << rates[i];
    EXPECT_EQ(tab.column(std::string("f").append(std::to_string(i + 1)))[0], s.f(i));
  }
}

// The rotations' metrics beside the translations': mrad in the JSON's "rotation" and in five CSV
// cells; a machine without orientation writes neither.
TEST(TrackingSeries, RotationMetricsInReportUnits) {
  Table2Metrics m;
  m.t_s = 0.25;
  m.e_max = 1.5e-3;
  ErrorExtrema r;
  r.e_max = 2e-3, r.e_tol = 3.5e-3, r.edot_max = 0.04, r.edot_tol = 0.07, r.e_max_run = 0.01;
  m.rotation = r;
  const nlohmann::json j = table2_json(m);
  EXPECT_DOUBLE_EQ(j.at("e_max_mm").get<double>(), 1.5);
  ASSERT_TRUE(j.contains("rotation"));
  EXPECT_DOUBLE_EQ(j.at("rotation").at("e_max_mrad").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j.at("rotation").at("e_tol_mrad").get<double>(), 3.5);
  EXPECT_DOUBLE_EQ(j.at("rotation").at("edot_tol_mrad_s").get<double>(), 70.0);
  EXPECT_DOUBLE_EQ(j.at("rotation").at("e_max_run_mrad").get<double>(), 10.0);
  EXPECT_EQ(rotation_csv_cells(m), "2,3.5,40,70,10");
  m.rotation.reset();
  EXPECT_FALSE(table2_json(m).contains("rotation"));
  EXPECT_EQ(rotation_csv_cells(m), ",,,,");
  EXPECT_EQ(rotation_csv_cells(std::nullopt), ",,,,");
}

}  // namespace
}  // namespace pkmlab
