// The tracking figures `pkmlab plot --figure NAME` draws from a machine's Table 2 time series
// (<machine's results>/table2/timeseries/<series>.csv into <machine's results>/figures/NAME):
// one list for the command, Makefile.plots' targets and REPORT.md's Table 2 subsection.
#pragma once

namespace pkmlab {

struct TrackingFigure {
  const char* name;
  const char* series;   // <the machine's results>/table2/timeseries/<series>.csv
  const char* title;    // the figure's title, and its caption in REPORT.md
  const char* machine;  // the machine type the figure is of: its data must be that machine's
};

inline constexpr TrackingFigure kTrackingFigures[] = {
    {"fig9", "idc_0.8", "Fig. 9: IDC, model masses x 0.8", "prc3"},
    {"fig11", "ridc1_0.8", "Fig. 11: RIDC(1), model masses x 0.8", "prc3"},
    {"fig12", "ridc2_0.8", "Fig. 12: RIDC(2), model masses x 0.8", "prc3"},
    {"fig14", "pbrc_0.8", "Fig. 14: PBRC, model masses x 0.8", "prc3"},
    // The Delta's (docs/MODEL.md section 6).
    {"delta_idc", "idc_0.8", "Delta, D1: IDC, model masses x 0.8", "delta"},
    {"delta_ridc", "ridc_bounds_0.8", "Delta, D1: RIDC(bounds), model masses x 0.8", "delta"},
    {"delta_pbrc", "pbrc_0.8", "Delta, D1: PBRC, model masses x 0.8", "delta"},
    {"delta_pd", "pd_0.8", "Delta, D1: PD+G, model masses x 0.8", "delta"},
    // The hexapod's (docs/MODEL.md section 10): the position's and the orientation's errors.
    {"hexapod_idc", "idc_0.8", "Hexapod, H1: IDC, model masses x 0.8", "hexapod"},
    {"hexapod_ridc", "ridc_bounds_0.8", "Hexapod, H1: RIDC(bounds), model masses x 0.8", "hexapod"},
    {"hexapod_pbrc", "pbrc_0.8", "Hexapod, H1: PBRC, model masses x 0.8", "hexapod"},
    {"hexapod_pd", "pd_0.8", "Hexapod, H1: PD+G, model masses x 0.8", "hexapod"},
};

}  // namespace pkmlab
