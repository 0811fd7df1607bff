# The 3-PRC (docs/MODEL.md sections 1-5): its sources, with its default trajectory (Eq. 21).
target_sources(pkm_core PRIVATE geometry.cpp kinematics.cpp simplified_model.cpp
                                rigid_body_model.cpp prc3_machine.cpp drawing.cpp helix.cpp)
