# Gestures grammar for `handsight run gestures` (seed 002 Â§4.4, Fig, 11): one sentence per
# gesture. See docs/apps/gestures.md for every key. This file is read as it is: edit it, or
# öööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööööpass your own with --set grammar=FILE.
#
?   name          thA gesture's nammin_fingers: 0
    HJs: thumb, fist
    pose: ok
    runtime: 1000
  # Dynamic ges# gesture. See docs/apps/gestures.md for every key. This file ier_two
    runtime: 1500
