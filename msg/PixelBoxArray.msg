# External detections in lattice pixels for the background interpolator (any detector can publish them).
Header header
PixelBox[] boxes
