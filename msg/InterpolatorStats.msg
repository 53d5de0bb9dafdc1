# What one update of the background interpolator did (published on interpolated/stats).
Header header
string method
uint32 holes              # kept polygons
uint32 dropped_contours   # contours below min_area
uint32 removed_pixels
uint32 filled_pixels      # removed pixels that got a return
uint32 no_return_pixels   # removed pixels left as no return
float32 processing_time_ms
