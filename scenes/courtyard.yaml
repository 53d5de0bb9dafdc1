# Courtyard: a Livox Avia on a tripod (1.5 m) at one end of a 15 m x 40 m courtyard, looking
# level along it. Facades on three sides, cobbled ground, parked cars, trees and bushes waving
# in the wind (background), six pedestrians walking (foreground), one of whom (ped_stopper)
# stops for 20 s and walks on. World frame: x along the courtyard, y to the left, z up, metres.
# Format: docs/simulator.md.
name: courtyard
description: Tripod-mounted Avia looking level along a 15 x 40 m courtyard with walking pedestrians.
sensor:
  model: avia
  position: [0.0, 0.0, 1.5]
  rpy_deg: [0, 0, 0]

objects:
  # --- static background --------------------------------------------------------------------
  - {name: ground, shape: plane, size: [60, 30], position: [22, 0, 0], reflectivity: 0.18}
  - {name: facade_left, shape: box, size: [44, 0.5, 14], position: [20, 7.75, 7], reflectivity: 0.35}
  - {name: facade_right, shape: box, size: [44, 0.5, 11], position: [20, -7.75, 5.5], reflectivity: 0.30}
  - {name: facade_end, shape: box, size: [0.5, 16, 16], position: [40.25, 0, 8], reflectivity: 0.40}
  - {name: facade_back, shape: box, size: [0.5, 16, 12], position: [-2.25, 0, 6], reflectivity: 0.40}
  # Doorway recess and a glassy shop front: depth steps and a darker material on the walls.
  - {name: door_left, shape: box, size: [2.0, 0.3, 2.6], position: [24, 7.35, 1.3], reflectivity: 0.08}
  - {name: shopfront_right, shape: box, size: [6.0, 0.2, 3.0], position: [14, -7.45, 1.5], reflectivity: 0.05}
  - {name: balcony_end, shape: box, size: [1.2, 5.0, 0.2], position: [39.4, 2.0, 6.0], reflectivity: 0.5}
  - name: car_parked_1
    position: [12.0, 5.9, 0]
    reflectivity: 0.55
    parts:
      - {shape: box, size: [4.3, 1.8, 0.75], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.3, 1.6, 0.55], offset: [-0.2, 0, 1.3], reflectivity: 0.1}
      - {shape: cylinder, radius: 0.32, height: 0.2, offset: [1.35, 0.8, 0.32], rpy_deg: [90, 0, 0], reflectivity: 0.04}
      - {shape: cylinder, radius: 0.32, height: 0.2, offset: [-1.35, 0.8, 0.32], rpy_deg: [90, 0, 0], reflectivity: 0.04}
  - name: car_parked_2
    position: [18.5, 5.9, 0]
    reflectivity: 0.25
    parts:
      - {shape: box, size: [4.6, 1.85, 0.8], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.5, 1.65, 0.55], offset: [-0.1, 0, 1.33], reflectivity: 0.1}
  - name: car_parked_3
    position: [27.0, -5.9, 0]
    rpy_deg: [0, 0, 180]
    reflectivity: 0.7
    parts:
      - {shape: box, size: [4.1, 1.75, 0.75], offset: [0, 0, 0.62]}
      - {shape: box, size: [2.1, 1.6, 0.5], offset: [-0.3, 0, 1.25], reflectivity: 0.1}
  - name: van_parked
    position: [34.0, 5.7, 0]
    reflectivity: 0.6
    parts:
      - {shape: box, size: [5.2, 2.0, 2.1], offset: [0, 0, 1.25]}
  - {name: bench_1, shape: box, size: [1.8, 0.5, 0.45], position: [9.0, -6.8, 0.225], reflectivity: 0.3}
  - {name: bench_2, shape: box, size: [1.8, 0.5, 0.45], position: [31.0, -6.8, 0.225], reflectivity: 0.3}
  - {name: bin_1, shape: cylinder, radius: 0.3, height: 0.9, position: [6.5, 6.9, 0.45], reflectivity: 0.2}
  - {name: lamp_post, shape: cylinder, radius: 0.08, height: 4.5, position: [21.0, -6.5, 2.25], reflectivity: 0.3}
  # --- calibration targets: retro-reflective boards (Livox reflectivity 151-255) facing the sensor; their centres give the camera registration's correspondences
  - {name: target_1, target: true, shape: plane, size: [0.6, 0.6], position: [6, 2.5, 1], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_2, target: true, shape: plane, size: [0.6, 0.6], position: [6, -2, 2.6], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_3, target: true, shape: plane, size: [0.6, 0.6], position: [9, 0.5, 0.6], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_4, target: true, shape: plane, size: [0.6, 0.6], position: [10, -4, 1.8], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_5, target: true, shape: plane, size: [0.6, 0.6], position: [12, 3, 3], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_6, target: true, shape: plane, size: [0.6, 0.6], position: [14, -1, 1.2], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_7, target: true, shape: plane, size: [0.6, 0.6], position: [16, 4.6, 1.4], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_8, target: true, shape: plane, size: [0.6, 0.6], position: [18, -5, 3.5], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_9, target: true, shape: plane, size: [0.6, 0.6], position: [20, 1.5, 2.2], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_10, target: true, shape: plane, size: [0.6, 0.6], position: [24, -2.5, 0.8], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_11, target: true, shape: plane, size: [0.6, 0.6], position: [27, 4, 4.5], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_12, target: true, shape: plane, size: [0.6, 0.6], position: [30, -4.5, 2], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_13, target: true, shape: plane, size: [0.6, 0.6], position: [34, 0, 5.5], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  - {name: target_14, target: true, shape: plane, size: [0.6, 0.6], position: [39.97, -3, 3], rpy_deg: [0, 90, 0], reflectivity: 0.9}
  # --- vegetation: background that moves (canopies sway, rays pass through gaps) --------------
  - name: tree_1
    position: [15.0, -5.0, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.18, height: 3.0, offset: [0, 0, 1.5]}
      - shape: ellipsoid
        radii: [2.0, 2.0, 1.8]
        offset: [0, 0, 4.6]
        reflectivity: 0.3
        sway: {amplitude: 0.12, frequency: 0.45, porosity: 0.25, depth: 0.4}
  - name: tree_2
    position: [25.0, 4.5, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.2, height: 3.2, offset: [0, 0, 1.6]}
      - shape: ellipsoid
        radii: [2.3, 2.3, 2.0]
        offset: [0, 0, 5.0]
        reflectivity: 0.3
        sway: {amplitude: 0.15, frequency: 0.38, porosity: 0.3, depth: 0.5}
  - name: tree_3
    position: [35.0, -4.5, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.16, height: 2.8, offset: [0, 0, 1.4]}
      - shape: ellipsoid
        radii: [1.8, 1.8, 1.7]
        offset: [0, 0, 4.3]
        reflectivity: 0.32
        sway: {amplitude: 0.1, frequency: 0.52, porosity: 0.25, depth: 0.35}
  - name: bush_1
    shape: ellipsoid
    radii: [1.2, 0.7, 0.6]
    position: [8.0, 6.6, 0.5]
    reflectivity: 0.35
    sway: {amplitude: 0.05, frequency: 0.8, porosity: 0.15, depth: 0.2}
  - name: bush_2
    shape: ellipsoid
    radii: [1.5, 0.8, 0.7]
    position: [21.0, -6.7, 0.6]
    reflectivity: 0.35
    sway: {amplitude: 0.06, frequency: 0.7, porosity: 0.15, depth: 0.25}
  - name: bush_3
    shape: ellipsoid
    radii: [1.0, 0.7, 0.55]
    position: [30.0, 6.8, 0.45]
    reflectivity: 0.35
    sway: {amplitude: 0.05, frequency: 0.9, porosity: 0.2, depth: 0.2}

  # --- pedestrians: dynamic objects (ground-truth foreground) -------------------------------
  # Body cylinder and head sphere; the object frame stands on the ground at the person's feet.
  - name: ped_stopper
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: cylinder, radius: 0.22, height: 1.45, offset: [0, 0, 0.725]}
      - {shape: sphere, radius: 0.12, offset: [0, 0, 1.6], reflectivity: 0.15}
    path:
      speed: 1.3
      loop: true
      waypoints:
        - {position: [6.0, 1.5, 0]}
        - {position: [20.0, 1.0, 0], pause: 20.0}
        - {position: [36.0, 2.0, 0], pause: 2.0}
        - {position: [21.0, 3.0, 0]}
  - name: ped_2
    dynamic: true
    reflectivity: 0.4
    parts:
      - {shape: cylinder, radius: 0.2, height: 1.55, offset: [0, 0, 0.775]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.68], reflectivity: 0.15}
    path:
      speed: 1.4
      loop: true
      start_time: 1.0
      waypoints:
        - {position: [38.0, -2.0, 0]}
        - {position: [8.0, -3.0, 0], pause: 1.0}
        - {position: [10.0, 3.5, 0]}
        - {position: [37.0, 0.0, 0], pause: 1.5}
  - name: ped_3
    dynamic: true
    reflectivity: 0.2
    parts:
      - {shape: cylinder, radius: 0.21, height: 1.5, offset: [0, 0, 0.75]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.62], reflectivity: 0.15}
    path:
      speed: 1.1
      loop: true
      waypoints:
        - {position: [12.0, -6.0, 0]}
        - {position: [14.0, 6.0, 0]}
        - {position: [30.0, 5.0, 0]}
        - {position: [29.0, -5.5, 0], pause: 3.0}
  - name: ped_4
    dynamic: true
    reflectivity: 0.5
    parts:
      - {shape: cylinder, radius: 0.19, height: 1.4, offset: [0, 0, 0.7]}
      - {shape: sphere, radius: 0.1, offset: [0, 0, 1.52], reflectivity: 0.15}
    path:
      speed: 1.2
      loop: true
      start_time: 4.0
      waypoints:
        - {position: [4.5, -4.0, 0]}
        - {position: [33.0, -3.5, 0]}
  - name: ped_5
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: cylinder, radius: 0.23, height: 1.6, offset: [0, 0, 0.8]}
      - {shape: sphere, radius: 0.12, offset: [0, 0, 1.73], reflectivity: 0.15}
    path:
      speed: 1.5
      loop: true
      start_time: 2.5
      waypoints:
        - {position: [25.0, 6.5, 0]}
        - {position: [25.0, -6.5, 0], pause: 0.5}
        - {position: [16.0, -1.0, 0]}
  - name: ped_child
    dynamic: true
    reflectivity: 0.45
    parts:
      - {shape: cylinder, radius: 0.15, height: 1.0, offset: [0, 0, 0.5]}
      - {shape: sphere, radius: 0.1, offset: [0, 0, 1.1], reflectivity: 0.15}
    path:
      speed: 1.0
      loop: true
      start_time: 3.0
      waypoints:
        - {position: [19.0, 2.5, 0]}
        - {position: [11.0, 0.5, 0]}
        - {position: [15.0, -3.0, 0], pause: 1.0}
