sensor: avia
integration_time: 0.1
max_points: 300000
model_path: /nonexistent/model.bin
width: 600
height: 600
