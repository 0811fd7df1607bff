# Pictures of the mechanisms (issue 15): each machine's drawing against its geometry, and
# `pkmlab draw`'s study (PNG, PDF, animated GIF, run.json; a refused pose writes nothing).
pkmlab_add_test(test_draw SOURCES test_drawing.cpp test_draw_study.cpp
                LIBS pkm_experiments PREFIX "draw.")
