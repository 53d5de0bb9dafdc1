# Per-frame statistics of the background segmenter (livox_surveillance/BackgroundSegmenter).
std_msgs/Header header
uint32 points              # points in the frame
uint32 foreground          # labelled 1
uint32 background          # labelled 0 (includes invalid and outside)
uint32 invalid             # no-return (0,0,0), NaN or Inf: background, not judged
uint32 outside             # outside the lattice: background, not judged
uint32 filter_removed      # foreground turned background by the spatial filter
uint32 filter_added        # background turned foreground by the spatial filter
uint32 objects             # foreground clusters kept by the spatial filter (0 when clustering is off)
float32 foreground_ratio   # foreground / judged points
float32 model_coverage     # percent of the lattice seen at least once
float32 processing_time_ms # segmenter time for this frame (projection, model, refinement)
uint32 tag_dropped         # returns dropped by the tag filter (firmware noise flags)
uint32 noise_removed       # foreground candidates removed as unflagged noise (DROR / persistence)
float32 visibility         # share of the expected background returns delivered (1 clear, NaN unknown)
bool skipped               # the frame was not labelled (see message)
string message             # why skipped, or a warning ("" when clean)
