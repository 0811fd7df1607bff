// Pictures of a mechanism (`pkmlab draw`) through the one gnuplot engine (plot.hpp): the
// machine's drawing (Machine::drawing) in 3-D with gravity pointing down the picture and equal
// scales on the three axes, each part (base, guides, actuated links, distal links, platform) in
// its own style, the joints as points and the desired path of the platform centre as a thin
// line; one pose as PNG + PDF, a motion as an animated GIF.
#pragma once

#include <string>
#include <vector>

#include "core/machine.hpp"
#include "experiments/plots/plot.hpp"

namespace pkmlab {

struct DrawingScene {
  std::vector<MechanismDrawing> frames;  // one per pose (every frame names its parts alike)
  std::vector<Vec3> centres;             // the platform centre of each frame
  std::vector<std::string> titles;       // one per frame, printed literally
  std::vector<Vec3> path;                // the desired path (may be empty)
  Vec3 gravity = Vec3(0, 0, -1);         // its direction points down the picture
};

// The first frame of `scene` as out_base.png and out_base.pdf. Throws pkmlab::Error for an empty
// scene, a non-finite coordinate or a failed rendering (naming the figure).
void plot_mechanism(const DrawingScene& scene, const std::string& out_base,
                    const FigureOptions& options = {"", 900, 800});
// Every frame of `scene`, in order, as out_base.gif, `delay_cs` (1/100 s) per frame, the axes'
// ranges fixed over all frames. Throws like plot_mechanism.
void animate_mechanism(const DrawingScene& scene, const std::string& out_base, int delay_cs,
                       const FigureOptions& options = {"", 640, 560});

}  // namespace pkmlab
