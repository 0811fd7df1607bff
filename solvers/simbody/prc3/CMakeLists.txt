# The 3-PRC's Simbody model: registered as "prc3" (solvers/simbody/CMakeLists.txt collects it).
pkmlab_simbody_model(prc3 simbody_prc3.cpp solvers/simbody/prc3/simbody_prc3.hpp
                     pkmlab::prc3::make_simbody_model)
