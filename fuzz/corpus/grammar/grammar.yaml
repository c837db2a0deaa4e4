# Gestures grammar for `handsight run gestures` (seed 004 §4.4, Fig. 11): one sentence per
# gesture. See docs/apps/gestures.md for every key. This file is read as it is: edit it, or
# pass your own with --set grammar=FILE.
#
#   name          the gesture's name (the seed's nameG), reported as the event's label
#   pose          the class the frame classifier must report (a label of the database)
#   min_fingers   at least this many stretched-finger joints (thumb/index/middle/ring/little)
#   HJs           the hand joints the gesture involves ("thumb, fist" or a list)
#   beginning_HJs / beginning_relation / beginning_pose   the first pose
#   ending_HJs    / ending_relation    / ending_pose      the last pose (absent = the same:
#                                                         a static gesture)
#   runtime       ms: dynamic = the most time from beginning to ending;
#                     static  = the longest one event lasts (a held pose repeats)
gestures:
  # Static gestures: the classes of the sim:depth database, one sentence each.
  - {name: fist, pose: fist, runtime: 1000}
  - {name: pointing, pose: pointing, runtime: 1000}
  - {name: number_two, pose: number_two, runtime: 1000}
  - {name: three, pose: three, runtime: 1000}
  - {name: four, pose: four, runtime: 1000}
  - {name: hi, pose: hi, runtime: 1000}
  - {name: thumbs_up, pose: thumbs_up, runtime: 1000}
  - {name: call, pose: call, runtime: 1000}
  - {name: rock, pose: rock, runtime: 1000}
  # The seed's own sentence for "OK" (Fig. 11): a thumb above the fist, plus the pose class.
  - name: ok
    min_fingers: 0
    HJs: thumb, fist
    pose: ok
    runtime: 1000
  # Dynamic gestures: the beginning pose, then the ending pose within runtime ms.
  - name: grab
    beginning_pose: hi
    ending_pose: fist
    runtime: 1500
  - name: release
    beginning_pose: fist
    ending_pose: hi
    runtime: 1500
  - name: point_then_two
    beginning_pose: pointing
    ending_pose: number_two
    runtime: 1500
