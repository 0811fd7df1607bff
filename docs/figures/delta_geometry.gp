# The Delta robot's geometry at home p = (0, 0, -1) m (docs/MODEL.md section 6.1), drawn from the
# default parameters (CIIRC's RL5-1450) with the closed-form IK of section 6.2.
#   gnuplot docs/figures/delta_geometry.gp   (writes docs/figures/delta_geometry.png)
r0 = 0.330; r3 = 0.125; l1 = 0.420; l2 = 1.055; pz = -1.0
# Arm 1 (e_1 = x): x cos q - z sin q = K with x = r3 - r0, z = pz; the root with the larger cos q.
X = r3 - r0; Z = pz; K = (X**2 + Z**2 + l1**2 - l2**2) / (2 * l1); R2 = X**2 + Z**2
rho = sqrt(R2 - K**2); s = (Z > 0) ? -1 : 1
cq = (K * X - s * rho * Z) / R2; sq = -(K * Z + s * rho * X) / R2; q = atan2(sq, cq)
Bx = r0 + l1 * cq; Bz = -l1 * sq
h = 0.05  # the parallelogram's half-width (illustrative; it does not enter the dynamics)

set terminal pngcairo size 1400,700 font ",11"
set output "docs/figures/delta_geometry.png"
set multiplot layout 1,2 title sprintf("Delta robot (CIIRC RL5-1450) at home p = (0, 0, -1) m: q_i = %.2f deg", q * 180 / pi)

# ---- top view (x, y): motor axes, elbows, platform
set title "Top view (z up, out of the page)"
set size ratio -1
set xrange [-0.85:0.95]; set yrange [-0.85:0.85]
set xlabel "x (m)"; set ylabel "y (m)"
unset key
set grid
do for [i = 0:2] {
  phi = 2 * pi * i / 3
  ex = cos(phi); ey = sin(phi); ax = -sin(phi); ay = cos(phi)
  # motor axis through A_i along a_i = e_z x e_i
  set arrow from r0 * ex - 0.12 * ax, r0 * ey - 0.12 * ay to r0 * ex + 0.12 * ax, r0 * ey + 0.12 * ay lw 3 lc rgb "gray40" nohead
  set arrow from r0 * ex, r0 * ey to r0 * ex + 0.1 * ax, r0 * ey + 0.1 * ay filled size 0.02,20 lw 1.5 lc rgb "black"
  set label sprintf("a_%d", i + 1) at r0 * ex + 0.13 * ax, r0 * ey + 0.13 * ay
  # upper arm A_i -> B_i (projected); the forearm pair, two bars B_i +- h a_i -> C_i +- h a_i
  set arrow from r0 * ex, r0 * ey to Bx * ex, Bx * ey lw 5 lc rgb "#1f77b4" nohead
  do for [k = -1:1:2] {
    set arrow from Bx * ex + k * h * ax, Bx * ey + k * h * ay to r3 * ex + k * h * ax, r3 * ey + k * h * ay lw 1.5 lc rgb "#d62728" nohead
  }
  set label sprintf("A_%d", i + 1) at r0 * ex - 0.05, r0 * ey + 0.04
  set label sprintf("B_%d", i + 1) at Bx * ex + 0.02, Bx * ey + 0.03
  set label sprintf("C_%d", i + 1) at r3 * ex + 0.01, r3 * ey - 0.05
  set label sprintf("arm %d: phi = %d deg", i + 1, 120 * i) at 0.95 * Bx * ex - 0.12, 0.95 * Bx * ey + 0.12 tc rgb "#1f77b4"
}
set object 1 polygon from r3, 0 to r3 * cos(2 * pi / 3), r3 * sin(2 * pi / 3) to r3 * cos(4 * pi / 3), r3 * sin(4 * pi / 3) to r3, 0 fc rgb "#ffdd99" fs solid 0.6 border lc rgb "black"
set arrow from 0, 0 to 0.25, 0 filled size 0.02,20 lw 1.5 lc rgb "black"
set arrow from 0, 0 to 0, 0.25 filled size 0.02,20 lw 1.5 lc rgb "black"
set label "x" at 0.26, -0.02; set label "y" at 0.01, 0.27; set label "p" at -0.04, -0.04
plot NaN
unset arrow; unset label; unset object 1

# ---- side view of arm 1 (the plane x-z through e_1)
set title "Arm 1 in its plane (x, z): q_1 below the horizontal, positive down"
set xrange [-0.2:0.9]; set yrange [-1.15:0.2]
set xlabel "x (m)"; set ylabel "z (m)"
set arrow from 0, 0 to r0, 0 lw 1 dt 2 lc rgb "gray40" nohead
set arrow from r0, 0 to r0 + 0.3, 0 lw 1 dt 3 lc rgb "gray40" nohead
set arrow from r0, 0 to Bx, Bz lw 5 lc rgb "#1f77b4" nohead
set arrow from Bx, Bz to r3, pz lw 2.5 lc rgb "#d62728" nohead
set arrow from -0.15, pz to r3, pz lw 6 lc rgb "#ffaa33" nohead
set object 2 circle at r0, 0 size 0.012 fc rgb "black" fs solid
set object 3 circle at Bx, Bz size 0.012 fc rgb "black" fs solid
set object 4 circle at r3, pz size 0.012 fc rgb "black" fs solid
set object 5 circle at r0, 0 size 0.12 arc [-q * 180 / pi:0] fs empty border lc rgb "black"
set label sprintf("q_1 = %.2f deg", q * 180 / pi) at r0 + 0.14, 0.03
set label "A_1 = r0 e_1; motor axis a_1 = e_z x e_1 = +y (into the page)" at -0.18, 0.13 font ",9"
set label "B_1 = A_1 + l1 (cos q_1 e_1 - sin q_1 e_z)" at 0.28, Bz - 0.08 font ",9"
set label "C_1 = p + r3 e_1" at r3 + 0.03, pz + 0.04
set object 6 circle at 0, pz size 0.01 fc rgb "black" fs solid
set label "p = (0, 0, -1)" at -0.12, pz - 0.05
set label "|C_1 - B_1| = l2" at (Bx + r3) / 2 + 0.03, (Bz + pz) / 2 - 0.06 font ",9"
set label "l1 = 0.420 m" at (r0 + Bx) / 2 - 0.08, Bz / 2 - 0.06 tc rgb "#1f77b4"
set label "l2 = 1.055 m" at (Bx + r3) / 2 + 0.03, (Bz + pz) / 2 tc rgb "#d62728"
set arrow from 0.75, -0.5 to 0.75, -0.75 filled size 0.03,20 lw 2 lc rgb "black"
set label "g (-z)" at 0.77, -0.62
set arrow from -0.15, -0.3 to -0.15, -0.1 filled size 0.02,20 lw 1.5 lc rgb "black"
set label "z" at -0.17, -0.07
set label "tau_1 > 0 turns the arm down (increasing q_1)" at -0.18, -1.11 font ",9"
plot NaN
unset multiplot
