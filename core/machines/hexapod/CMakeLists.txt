# The Gough-Stewart platform (docs/MODEL.md section 10): its sources, with its default trajectory
# H1.
target_sources(pkm_core PRIVATE geometry.cpp kinematics.cpp simplified_model.cpp
                                rigid_body_model.cpp base_parameters.cpp hexapod_machine.cpp
                                drawing.cpp h1.cpp)
