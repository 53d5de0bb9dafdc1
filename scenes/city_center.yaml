# City centre: a Livox Avia on a building at 12 m, tilted 25 deg down over a square and a
# junction. Two streets cross 30-60 m ahead; a tram runs along one, cars on both, cyclists and
# pedestrians cross the square. Ranges are long (15-90 m), so objects get few points.
# World frame: x ahead of the sensor, y to the left, z up, metres. Format: docs/simulator.md.
name: city_center
description: Raised Avia tilted down over a city square and junction with cars, a tram, cyclists and pedestrians.
sensor:
  model: avia
  position: [0.0, 0.0, 12.0]
  rpy_deg: [0, 25, 0]

objects:
  # --- static background --------------------------------------------------------------------
  - {name: ground, shape: plane, size: [240, 200], position: [90, 0, 0], reflectivity: 0.12}
  - {name: square_paving, shape: box, size: [28, 40, 0.15], position: [22, 0, 0.075], reflectivity: 0.25}
  - {name: block_nw, shape: box, size: [30, 30, 22], position: [95, 45, 11], reflectivity: 0.35}
  - {name: block_ne, shape: box, size: [30, 30, 18], position: [95, -45, 9], reflectivity: 0.3}
  - {name: block_far, shape: box, size: [20, 60, 26], position: [120, 0, 13], reflectivity: 0.4}
  - {name: block_w, shape: box, size: [40, 20, 15], position: [25, 38, 7.5], reflectivity: 0.3}
  - {name: block_e, shape: box, size: [40, 20, 15], position: [25, -38, 7.5], reflectivity: 0.33}
  - {name: tram_stop_roof, shape: box, size: [12, 2.5, 0.2], position: [55, 8, 3.0], reflectivity: 0.5}
  - {name: tram_stop_post_1, shape: cylinder, radius: 0.1, height: 3.0, position: [50, 8, 1.5], reflectivity: 0.4}
  - {name: tram_stop_post_2, shape: cylinder, radius: 0.1, height: 3.0, position: [60, 8, 1.5], reflectivity: 0.4}
  - {name: kiosk, shape: box, size: [3, 3, 3], position: [18, -10, 1.5], reflectivity: 0.45}
  - {name: fountain, shape: cylinder, radius: 3.0, height: 0.8, position: [24, 6, 0.4], reflectivity: 0.3}
  - {name: parked_car, shape: box, size: [4.4, 1.8, 1.45], position: [38, -16, 0.725], reflectivity: 0.6}
  - name: tree_square_1
    position: [14, 12, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.25, height: 4.0, offset: [0, 0, 2.0]}
      - shape: ellipsoid
        radii: [3.0, 3.0, 2.5]
        offset: [0, 0, 6.0]
        reflectivity: 0.3
        sway: {amplitude: 0.15, frequency: 0.35, porosity: 0.3, depth: 0.6}
  - name: tree_square_2
    position: [30, -12, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.25, height: 4.0, offset: [0, 0, 2.0]}
      - shape: ellipsoid
        radii: [2.8, 2.8, 2.4]
        offset: [0, 0, 5.8]
        reflectivity: 0.3
        sway: {amplitude: 0.15, frequency: 0.4, porosity: 0.3, depth: 0.6}

  # --- calibration targets: retro-reflective boards (Livox reflectivity 151-255) facing the sensor; their centres give the camera registration's correspondences
  - {name: target_1, target: true, shape: plane, size: [1, 1], position: [13, 2, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_2, target: true, shape: plane, size: [1, 1], position: [13, -3, 2.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_3, target: true, shape: plane, size: [1, 1], position: [15, 5, 1.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_4, target: true, shape: plane, size: [1, 1], position: [16, -6, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_5, target: true, shape: plane, size: [1, 1], position: [18, 0, 2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_6, target: true, shape: plane, size: [1, 1], position: [20, 8, 1.2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_7, target: true, shape: plane, size: [1, 1], position: [21, -2, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_8, target: true, shape: plane, size: [1, 1], position: [23, -7, 2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_9, target: true, shape: plane, size: [1, 1], position: [26, 2, 3], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_10, target: true, shape: plane, size: [1, 1], position: [28, -5, 1.2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_11, target: true, shape: plane, size: [1, 1], position: [30, 9, 2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_12, target: true, shape: plane, size: [1, 1], position: [33, -1, 2.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_13, target: true, shape: plane, size: [1, 1], position: [36, -8, 1.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_14, target: true, shape: plane, size: [1, 1], position: [38, 5, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_15, target: true, shape: plane, size: [1, 1], position: [42, 0, 3], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_16, target: true, shape: plane, size: [1, 1], position: [45, -6, 2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  # --- traffic: dynamic objects (ground-truth foreground) -----------------------------------
  # Street A runs along y at x = 60 (tram and cars); street B along x at y = -22 (cars).
  - name: tram
    dynamic: true
    reflectivity: 0.55
    parts:
      - {shape: box, size: [30, 2.6, 3.3], offset: [0, 0, 1.95]}
    path:
      speed: 8.0
      loop: true
      waypoints:
        - {position: [62, 90, 0]}
        - {position: [62, 10, 0], speed: 3.0}
        - {position: [62, 4, 0], pause: 15.0}
        - {position: [62, -90, 0], pause: 10.0}
  - name: car_a1
    dynamic: true
    reflectivity: 0.7
    parts:
      - {shape: box, size: [4.5, 1.8, 0.8], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.4, 1.6, 0.55], offset: [-0.2, 0, 1.3], reflectivity: 0.1}
    path:
      speed: 11.0
      loop: true
      waypoints:
        - {position: [57, -90, 0]}
        - {position: [57, 90, 0], pause: 4.0}
  - name: car_a2
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: box, size: [4.2, 1.8, 0.8], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.2, 1.6, 0.55], offset: [-0.2, 0, 1.3], reflectivity: 0.1}
    path:
      speed: 9.0
      loop: true
      start_time: 6.0
      waypoints:
        - {position: [67, 90, 0]}
        - {position: [67, -90, 0], pause: 3.0}
  - name: car_b1
    dynamic: true
    reflectivity: 0.5
    parts:
      - {shape: box, size: [4.6, 1.9, 0.85], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.5, 1.7, 0.55], offset: [-0.2, 0, 1.33], reflectivity: 0.1}
    path:
      speed: 10.0
      loop: true
      waypoints:
        - {position: [5, -24, 0]}
        - {position: [52, -24, 0], speed: 4.0}
        - {position: [56, -24, 0], pause: 6.0}
        - {position: [140, -24, 0], pause: 2.0}
  - name: van_b2
    dynamic: true
    reflectivity: 0.65
    parts:
      - {shape: box, size: [5.5, 2.0, 2.3], offset: [0, 0, 1.35]}
    path:
      speed: 8.0
      loop: true
      start_time: 3.0
      waypoints:
        - {position: [140, -20, 0]}
        - {position: [5, -20, 0], pause: 5.0}
  - name: cyclist_1
    dynamic: true
    reflectivity: 0.35
    parts:
      - {shape: box, size: [1.7, 0.2, 0.9], offset: [0, 0, 0.55]}
      - {shape: cylinder, radius: 0.2, height: 0.8, offset: [0, 0, 1.3]}
      - {shape: sphere, radius: 0.13, offset: [0, 0, 1.85], reflectivity: 0.5}
    path:
      speed: 4.5
      loop: true
      waypoints:
        - {position: [10, 20, 0]}
        - {position: [45, -5, 0]}
        - {position: [45, -20, 0], pause: 2.0}
        - {position: [12, -18, 0]}
  - name: cyclist_2
    dynamic: true
    reflectivity: 0.4
    parts:
      - {shape: box, size: [1.7, 0.2, 0.9], offset: [0, 0, 0.55]}
      - {shape: cylinder, radius: 0.2, height: 0.8, offset: [0, 0, 1.3]}
      - {shape: sphere, radius: 0.13, offset: [0, 0, 1.85], reflectivity: 0.5}
    path:
      speed: 5.0
      loop: true
      start_time: 5.0
      waypoints:
        - {position: [58.5, -80, 0]}
        - {position: [58.5, 80, 0], pause: 3.0}
  - name: ped_square_1
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: cylinder, radius: 0.22, height: 1.5, offset: [0, 0, 0.75]}
      - {shape: sphere, radius: 0.12, offset: [0, 0, 1.62], reflectivity: 0.15}
    path:
      speed: 1.3
      loop: true
      waypoints:
        - {position: [12, -5, 0]}
        - {position: [35, 15, 0], pause: 8.0}
        - {position: [20, -15, 0]}
  - name: ped_square_2
    dynamic: true
    reflectivity: 0.45
    parts:
      - {shape: cylinder, radius: 0.2, height: 1.6, offset: [0, 0, 0.8]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.7], reflectivity: 0.15}
    path:
      speed: 1.4
      loop: true
      start_time: 2.0
      waypoints:
        - {position: [32, -14, 0]}
        - {position: [16, 14, 0], pause: 1.0}
        - {position: [30, 2, 0]}
  - name: ped_crossing
    dynamic: true
    reflectivity: 0.35
    parts:
      - {shape: cylinder, radius: 0.21, height: 1.55, offset: [0, 0, 0.775]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.66], reflectivity: 0.15}
    path:
      speed: 1.2
      loop: true
      start_time: 1.0
      waypoints:
        - {position: [48, 6, 0], pause: 12.0}
        - {position: [72, 6, 0], pause: 6.0}

# The survey scanner beside the sensor turned 35 deg to the right (to the left, the square's
# ground alone gave the fine stage too little to converge on from 5 deg / 0.5 m off).
reference:
  survey_rpy_deg: [0, 25, -35]
