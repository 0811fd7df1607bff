# The hexapod's Simbody model: registered as "hexapod" (solvers/simbody/CMakeLists.txt collects it).
pkmlab_simbody_model(hexapod simbody_hexapod.cpp solvers/simbody/hexapod/simbody_hexapod.hpp
                     pkmlab::hexapod::make_simbody_model)
