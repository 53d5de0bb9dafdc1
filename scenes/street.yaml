# Street: a Livox Avia on a building wall at 5 m, tilted 25 deg down, looking across a street:
# near sidewalk (x 0-4 m; seen from x = 2.8 m on), a parking lane and two traffic lanes (x 4-11 m), the far sidewalk
# (x 11-14 m) with street trees and a bus shelter, shop facades at x = 14.5 m. Traffic crosses
# the field of view sideways (cars at 8-11 m/s, a cyclist, a bus), pedestrians walk both
# sidewalks, one waits 15 s at the bus stop, a delivery van pulls into the parking lane for 20 s.
# Written after the segmenter's defaults were fixed and never used to choose them: the held-out
# scene of docs/segmenter.md. World frame: x away from the wall, y to the left, z up, metres.
# Format: docs/simulator.md.
name: street
description: Wall-mounted Avia tilted down across a street with sideways traffic, cyclists and pedestrians.
sensor:
  model: avia
  position: [0.0, 0.0, 5.0]
  rpy_deg: [0, 25, 0]

objects:
  # --- static background --------------------------------------------------------------------
  - {name: ground, shape: plane, size: [80, 120], position: [20, 0, 0], reflectivity: 0.12}
  - {name: sidewalk_near, shape: box, size: [4.0, 120, 0.15], position: [2.0, 0, 0.075], reflectivity: 0.3}
  - {name: sidewalk_far, shape: box, size: [3.5, 120, 0.15], position: [12.75, 0, 0.075], reflectivity: 0.3}
  - {name: facade_far, shape: box, size: [0.5, 120, 16], position: [14.75, 0, 8], reflectivity: 0.35}
  - {name: shop_window_1, shape: box, size: [0.2, 5.0, 2.6], position: [14.45, 3.0, 1.6], reflectivity: 0.05}
  - {name: shop_door, shape: box, size: [0.3, 1.6, 2.4], position: [14.4, -2.5, 1.2], reflectivity: 0.08}
  - {name: awning, shape: box, size: [1.2, 6.0, 0.15], position: [13.9, 3.0, 3.2], reflectivity: 0.45}
  - {name: bus_shelter_roof, shape: box, size: [1.6, 4.0, 0.15], position: [12.6, -5.0, 2.6], reflectivity: 0.5}
  - {name: bus_shelter_back, shape: box, size: [0.1, 4.0, 2.2], position: [13.4, -5.0, 1.25], reflectivity: 0.1}
  - {name: bollard_1, shape: cylinder, radius: 0.1, height: 0.9, position: [3.9, 2.0, 0.45], reflectivity: 0.5}
  - {name: bollard_2, shape: cylinder, radius: 0.1, height: 0.9, position: [3.9, -1.0, 0.45], reflectivity: 0.5}
  - {name: sign_post, shape: cylinder, radius: 0.05, height: 2.8, position: [11.3, 1.0, 1.4], reflectivity: 0.4}
  - {name: sign, shape: box, size: [0.05, 0.6, 0.6], position: [11.3, 1.0, 2.5], reflectivity: 0.8}
  - name: car_parked_near
    position: [5.1, 9.5, 0]
    reflectivity: 0.45
    parts:
      - {shape: box, size: [4.3, 1.8, 0.75], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.3, 1.6, 0.55], offset: [-0.2, 0, 1.3], reflectivity: 0.1}
    rpy_deg: [0, 0, 90]
  - name: car_parked_far
    position: [5.1, -10.0, 0]
    reflectivity: 0.6
    rpy_deg: [0, 0, 90]
    parts:
      - {shape: box, size: [4.5, 1.8, 0.8], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.4, 1.6, 0.55], offset: [-0.1, 0, 1.33], reflectivity: 0.1}
  # --- calibration targets: retro-reflective boards (Livox reflectivity 151-255) facing the sensor; their centres give the camera registration's correspondences
  - {name: target_1, target: true, shape: plane, size: [0.6, 0.6], position: [14.4, -0.5, 2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_2, target: true, shape: plane, size: [0.6, 0.6], position: [14.4, 7, 2.2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_3, target: true, shape: plane, size: [0.6, 0.6], position: [14.4, -6.5, 2.8], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_4, target: true, shape: plane, size: [0.6, 0.6], position: [11.6, 3.5, 1.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_5, target: true, shape: plane, size: [0.6, 0.6], position: [11.6, -2.5, 2.4], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_6, target: true, shape: plane, size: [0.6, 0.6], position: [9, 5, 0.8], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_7, target: true, shape: plane, size: [0.6, 0.6], position: [8, -4, 1.2], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_8, target: true, shape: plane, size: [0.6, 0.6], position: [6.5, 1, 0.6], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_9, target: true, shape: plane, size: [0.6, 0.6], position: [4.5, 3, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_10, target: true, shape: plane, size: [0.6, 0.6], position: [4.5, -2, 0.5], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_11, target: true, shape: plane, size: [0.6, 0.6], position: [5.5, 0, 1.8], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  - {name: target_12, target: true, shape: plane, size: [0.6, 0.6], position: [12.6, 5, 1], rpy_deg: [0, 110, 0], reflectivity: 0.9}
  # --- vegetation: street trees on the far sidewalk, a planter on the near one ---------------
  - name: street_tree_1
    position: [12.0, 0.0, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.15, height: 3.2, offset: [0, 0, 1.6]}
      - shape: ellipsoid
        radii: [1.6, 1.6, 1.5]
        offset: [0, 0, 4.6]
        reflectivity: 0.3
        sway: {amplitude: 0.12, frequency: 0.5, porosity: 0.3, depth: 0.4}
  - name: street_tree_2
    position: [12.0, 8.0, 0]
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.15, height: 3.0, offset: [0, 0, 1.5]}
      - shape: ellipsoid
        radii: [1.5, 1.5, 1.4]
        offset: [0, 0, 4.3]
        reflectivity: 0.3
        sway: {amplitude: 0.1, frequency: 0.6, porosity: 0.25, depth: 0.35}
  - name: planter
    shape: ellipsoid
    radii: [0.6, 1.4, 0.5]
    position: [3.4, -3.5, 0.5]
    reflectivity: 0.35
    sway: {amplitude: 0.04, frequency: 1.0, porosity: 0.15, depth: 0.15}

  # --- traffic: dynamic objects crossing the view sideways ----------------------------------
  # Each vehicle drives through the view in its lane and returns behind the far facade, out of
  # sight, before its next pass.
  - name: car_eastbound
    dynamic: true
    reflectivity: 0.55
    parts:
      - {shape: box, size: [4.4, 1.8, 0.75], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.3, 1.6, 0.55], offset: [-0.2, 0, 1.3], reflectivity: 0.1}
    path:
      speed: 9.0
      loop: true
      start_time: 2.0
      waypoints:
        - {position: [7.2, -40, 0]}
        - {position: [7.2, 40, 0], speed: 20.0}
        - {position: [40, 40, 0], speed: 20.0}
  - name: car_westbound
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: box, size: [4.7, 1.85, 0.8], offset: [0, 0, 0.65]}
      - {shape: box, size: [2.5, 1.65, 0.55], offset: [-0.1, 0, 1.35], reflectivity: 0.1}
    path:
      speed: 11.0
      loop: true
      start_time: 6.0
      waypoints:
        - {position: [9.6, 40, 0]}
        - {position: [9.6, -40, 0], speed: 20.0}
        - {position: [40, -40, 0], speed: 20.0}
  - name: bus
    dynamic: true
    reflectivity: 0.65
    parts:
      - {shape: box, size: [11.5, 2.5, 2.9], offset: [0, 0, 1.75]}
    path:
      speed: 7.0
      loop: true
      start_time: 14.0
      waypoints:
        - {position: [9.6, 45, 0]}
        - {position: [9.6, -45, 0], speed: 20.0}
        - {position: [40, -45, 0], speed: 20.0}
        - {position: [40, 45, 0], speed: 20.0}
  - name: cyclist
    dynamic: true
    reflectivity: 0.4
    parts:
      - {shape: box, size: [1.7, 0.5, 1.0], offset: [0, 0, 0.5]}
      - {shape: cylinder, radius: 0.18, height: 0.7, offset: [0, 0, 1.35], reflectivity: 0.3}
      - {shape: sphere, radius: 0.13, offset: [0, 0, 1.85], reflectivity: 0.6}
    path:
      speed: 4.5
      loop: true
      start_time: 3.0
      waypoints:
        - {position: [6.3, -30, 0]}
        - {position: [6.3, 30, 0], speed: 15.0}
        - {position: [40, 30, 0], speed: 15.0}
        - {position: [40, -30, 0], speed: 15.0}
  - name: delivery_van
    dynamic: true
    reflectivity: 0.7
    parts:
      - {shape: box, size: [5.4, 2.0, 2.2], offset: [0, 0, 1.3]}
    path:
      speed: 6.0
      loop: true
      start_time: 10.0
      waypoints:
        - {position: [9.6, 45, 0]}
        - {position: [9.6, 8, 0]}
        - {position: [5.2, 0.5, 0], pause: 20.0}
        - {position: [9.6, -7, 0]}
        - {position: [9.6, -45, 0], speed: 20.0}
        - {position: [40, -45, 0], speed: 20.0}
        - {position: [40, 45, 0], speed: 20.0}

  # --- pedestrians ------------------------------------------------------------------------------
  - name: ped_near_1
    dynamic: true
    reflectivity: 0.3
    parts:
      - {shape: cylinder, radius: 0.21, height: 1.5, offset: [0, 0, 0.75]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.62], reflectivity: 0.15}
    path:
      speed: 1.3
      loop: true
      waypoints:
        - {position: [3.2, -14, 0]}
        - {position: [3.0, 14, 0]}
  - name: ped_near_2
    dynamic: true
    reflectivity: 0.45
    parts:
      - {shape: cylinder, radius: 0.19, height: 1.6, offset: [0, 0, 0.8]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.72], reflectivity: 0.15}
    path:
      speed: 1.5
      loop: true
      start_time: 5.0
      waypoints:
        - {position: [2.9, 12, 0]}
        - {position: [3.5, -12, 0], pause: 2.0}
  - name: ped_far_1
    dynamic: true
    reflectivity: 0.35
    parts:
      - {shape: cylinder, radius: 0.2, height: 1.55, offset: [0, 0, 0.775]}
      - {shape: sphere, radius: 0.11, offset: [0, 0, 1.67], reflectivity: 0.15}
    path:
      speed: 1.2
      loop: true
      start_time: 1.0
      waypoints:
        - {position: [12.5, 16, 0]}
        - {position: [12.8, -16, 0]}
  - name: ped_bus_stop
    dynamic: true
    reflectivity: 0.25
    parts:
      - {shape: cylinder, radius: 0.22, height: 1.7, offset: [0, 0, 0.85]}
      - {shape: sphere, radius: 0.12, offset: [0, 0, 1.82], reflectivity: 0.15}
    path:
      speed: 1.1
      loop: true
      start_time: 4.0
      waypoints:
        - {position: [12.4, 15, 0]}
        - {position: [12.5, -4.5, 0], pause: 15.0}
        - {position: [12.6, -16, 0]}
  - name: ped_crossing
    dynamic: true
    reflectivity: 0.4
    parts:
      - {shape: cylinder, radius: 0.2, height: 1.45, offset: [0, 0, 0.725]}
      - {shape: sphere, radius: 0.1, offset: [0, 0, 1.55], reflectivity: 0.15}
    path:
      speed: 1.4
      loop: true
      start_time: 8.0
      waypoints:
        - {position: [3.0, -3.0, 0]}
        - {position: [12.0, -2.0, 0], pause: 1.0}
        - {position: [12.5, 14, 0]}
        - {position: [3.0, 14, 0]}
