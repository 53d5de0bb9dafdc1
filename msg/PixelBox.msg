# A detection as a box in lattice pixels (top-left corner and size; may be fractional).
float32 x
float32 y
float32 width
float32 height
