frame_integrator:
  integration_time: 0.2
  time_field: offset_time
background_segmenter:
  filter_enabled: true
  max_points: 1000
