# The object catalog: what each graspable object is, physically and to the camera.
# Shared by the house file (which places objects) and perception (which finds them).
#
#   shape:    cylinder | sphere | box
#   radius, height (cylinder), radius (sphere), size [sx, sy, sz] (box): metres
#   mass: kg;  friction: lateral friction coefficient (grasping needs >= 0.8)
#   color:    RGB 0-1 used to render it; it must fall inside its HSV range
#   hsv:      one or more [low, high] ranges in OpenCV's HSV (H 0-179, S and V 0-255). A range whose low H
#             is greater than its high H wraps around red (e.g. [170, ...] .. [8, ...]).
objects:
  drink:
    shape: cylinder
    radius: 0.033
    height: 0.12
    mass: 0.35
    friction: 1.0
    color: [1.0, 0.45, 0.0]
    hsv: [[[10, 200, 50], [20, 255, 255]]]
  pringles:
    shape: cylinder
    radius: 0.033
    height: 0.225
    mass: 0.19
    friction: 1.0
    color: [0.95, 0.92, 0.05]
    hsv: [[[25, 50, 50], [35, 255, 255]]]
  apple:
    shape: sphere
    radius: 0.04
    mass: 0.15
    friction: 1.0
    color: [0.8, 0.03, 0.05]
    hsv: [[[170, 120, 40], [5, 255, 255]]]
  # Clutter: things in the catalog's colours that are none of the objects a task asks for. Scenarios may put
  # them on a surface; perception must reject them (`servicebot train-recognizer` trains them as "none").
  orange ball:
    shape: sphere
    radius: 0.05
    mass: 0.1
    friction: 1.0
    color: [1.0, 0.45, 0.0]
    hsv: [[[10, 200, 50], [20, 255, 255]]]
  red box:
    shape: box
    size: [0.08, 0.08, 0.06]
    mass: 0.1
    friction: 1.0
    color: [0.8, 0.03, 0.05]
    hsv: [[[170, 120, 40], [5, 255, 255]]]
  yellow box:
    shape: box
    size: [0.12, 0.08, 0.08]
    mass: 0.1
    friction: 1.0
    color: [0.95, 0.92, 0.05]
    hsv: [[[25, 50, 50], [35, 255, 255]]]
