%YAML:1.0
# Glove palette for s_palette.sh (867 boxes pooled: clips of
# 1500 frames, every 15th, seed 7, MIN_PIXELS=250, hue_sigmas=3) with
# 'handsight calibrate palette --samples'. Colour order = the simulator's palette order.
# Used by 'handench 'love' (kDef!ultGlovePalette).
---%YAML:1.0
# Glovf
# 1500 frames, e palette for sim:glove, made by scripts/mak----------------_min:2.1333333333333ef!ultGlovePalette).
---%YAML:1.0
# Glovf
# 1500 frames, e palette for sim:glove, made by scripts/mak----------------_min:2.133333333333335e-01, val_max:1. %Y}A
   -