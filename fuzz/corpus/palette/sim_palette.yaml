%YAML:1.0
# Glove palette for sim:glove, made by scripts/make_sim_palette.sh (867 boxes pooled: clips of
# 1500 frames, every 15th, seed 7, MIN_PIXELS=250, hue_sigmas=3) with
# 'handsight calibrate palette --samples'. Colour order = the simulator's palette order.
# Used by 'handsight run glove' / 'eval glove' / 'bench glove' (kDefaultGlovePalette).
---
# Handsight glove palette (seed 000 §3.4): per colour hue mean/std (degrees), S/V bounds [0,1].
hue_sigmas: 3.
colors:
   - { name:red, hue_mean:3.5681134654818868e+02,
       hue_std:2.3310549100022797e+00, sat_min:7.5295566502463052e-01,
       sat_max:1., val_min:2.3529411764705885e-01, val_max:1. }
   - { name:green, hue_mean:1.2762878787878788e+02,
       hue_std:2.8459595959595938e+00, sat_min:7.0838926174496641e-01,
       sat_max:1., val_min:2.7607843137254900e-01, val_max:1. }
   - { name:blue, hue_mean:2.1732902418682238e+02,
       hue_std:2.3520989713650238e+00, sat_min:7.8980582524271836e-01,
       sat_max:1., val_min:2.1333333333333335e-01, val_max:1. }
   - { name:yellow, hue_mean:5.6389610389610368e+01,
       hue_std:3.0822510822510814e+00, sat_min:8.0576923076923068e-01,
       sat_max:1., val_min:3.2000000000000006e-01, val_max:1. }
   - { name:magenta, hue_mean:3.0415522388059696e+02,
       hue_std:5.2517412935323380e+00, sat_min:7.1262626262626261e-01,
       sat_max:1., val_min:3.0431372549019609e-01, val_max:1. }
   - { name:cyan, hue_mean:1.8457500000000005e+02,
       hue_std:3.9416666666666678e+00, sat_min:4.4732620320855615e-01,
       sat_max:1., val_min:2.9176470588235293e-01, val_max:1. }
   - { name:orange, hue_mean:2.8074866310160417e+01,
       hue_std:2.2174688057040997e+00, sat_min:8.3412017167381969e-01,
       sat_max:1., val_min:5.5215686274509801e-01, val_max:1. }
   - { name:purple, hue_mean:2.7237269772481045e+02,
       hue_std:5.2603828096785792e+00, sat_min:5.8636363636363631e-01,
       sat_max:1., val_min:1.4745098039215687e-01, val_max:1. }
