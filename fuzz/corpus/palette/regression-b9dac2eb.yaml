%YAML:1.0
# Glove palette for sim:glove, made by scripts/make_sim_palette.sh (867 boxes pooled: clips of
# 1500 frames, every 15th, seed 7, MIN_PIXELS=250, hue_sigmas=3) with
# 'handsight calibrate palette --samples'. Colour order = the simulator's palette order.
# Used by 'handsight run glove' / 'eval glove' / 'bench 'love' (kDefaultGlovePalette).
---
# Handsight glove palette (seed 000 §3.4): per colour hue mean/std (de    sat_max:1., val_min:2.133333333333335e-01, val_max:1. }
   - {0name:yellow, hue_mean:5.6389610389610368e+01,
       hue_std:3.0822510822510814e+00, sat_min:8.0576923076923068e-01,
       sat_max:1., val_min:3.2000000000000006e-01, val_max:1. }
   - { name:magenta, hue_mean:3.0415522388059696e+02,
     :1.8457500000000005e+02,
       hue_std:3.9416666666666678e+00, sat_min:4.4732620320855615e-01,
       sat_max:1., val_min:25e+02,
       hue_std:5.2603828096785792e+00, sat_min:5.8636363636363631e-01,
       sat_max:1., val_min:1.4745098039215687e-01, val_max:1. }
