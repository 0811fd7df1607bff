# The Delta's Simbody model: registered as "delta" (solvers/simbody/CMakeLists.txt collects it).
pkmlab_simbody_model(delta simbody_delta.cpp solvers/simbody/delta/simbody_delta.hpp
                     pkmlab::delta::make_simbody_model)
