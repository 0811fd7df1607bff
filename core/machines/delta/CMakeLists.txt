# The Delta robot (docs/MODEL.md section 6): its sources, with its default trajectory D1.
target_sources(pkm_core PRIVATE geometry.cpp kinematics.cpp simplified_model.cpp
                                rigid_body_model.cpp delta_machine.cpp drawing.cpp delta_d1.cpp)
