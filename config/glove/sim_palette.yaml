%YAML:1.0
# Glove palette for sim:glove, made by scripts/make_sim_palette.sh (8 + 45 merged boxes; clips of
# 24 + 6 frames, seed 7, MIN_PIXELS=250, STRIDE=2, hue_sigmas=3) with
# 'handsight calibrate palette [--merge]'. Colour order = the simulator's palette order.
# Used by 'handsight run glove' / 'eval glove' / 'bench glove' (kDefaultGlovePalette).
---
# Handsight glove palette (seed 000 §3.4): per colour hue mean/std (degrees), S/V bounds [0,1].
hue_sigmas: 3.
colors:
   - { name:red, hue_mean:3.5752139262737785e+02,
       hue_std:1.7176175472702748e+00, sat_min:4.1513761467889909e-01,
       sat_max:1., val_min:3.2352941176470590e-01, val_max:1. }
   - { name:green, hue_mean:1.2706627701533330e+02,
       hue_std:1.6898116685644216e+00, sat_min:3.9130434782608697e-01,
       sat_max:1., val_min:2.5098039215686274e-01, val_max:1. }
   - { name:blue, hue_mean:2.1693687198031341e+02,
       hue_std:1.6055611723328316e+00, sat_min:4.3301435406698563e-01,
       sat_max:1., val_min:2.9803921568627451e-01, val_max:1. }
   - { name:yellow, hue_mean:5.5776129305149531e+01,
       hue_std:1.5000000000000000e+00, sat_min:4.5541401273885351e-01,
       sat_max:1., val_min:2.9019607843137257e-01, val_max:1. }
   - { name:magenta, hue_mean:3.0767929051919089e+02,
       hue_std:1.6131326577035137e+00, sat_min:3.9090909090909093e-01,
       sat_max:1., val_min:2.5686274509803919e-01, val_max:1. }
   - { name:cyan, hue_mean:1.8133806914168167e+02,
       hue_std:2.0264193461531654e+00, sat_min:4.0285714285714286e-01,
       sat_max:1., val_min:3.4313725490196079e-01, val_max:1. }
   - { name:orange, hue_mean:2.8042161964570482e+01,
       hue_std:1.6569135129604906e+00, sat_min:4.5708154506437770e-01,
       sat_max:1., val_min:4.3921568627450980e-01, val_max:1. }
   - { name:purple, hue_mean:2.7235304651207468e+02,
       hue_std:2.3145106409431420e+00, sat_min:3.4394904458598724e-01,
       sat_max:1., val_min:2.0980392156862746e-01, val_max:1. }
