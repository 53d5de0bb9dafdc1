#!/usr/bin/python3
"""Where the interpolator removed pixels, against the simulator's truth: for one update of a
process_bag output bag, the removed pixels whose unfilled model (background_image) is within 5 cm
of the true object-free background (/livox/background_range_image), nearer (an object absorbed),
farther, or without a return; and, pooled over every update, the MAE on the whole image (every
pixel where it and the truth have a return) of the published background against the model's own.
With OUT.ppm, also an image of them (green: the model was right;
red: nearer; blue: farther; grey: the truth's range).
usage: removed_mask_breakdown.py OUT.bag [UPDATE (default: the last)] [OUT.ppm]"""
import sys
import numpy as np
import rosbag


def image(m):
    return np.frombuffer(m.data, np.float32 if m.encoding == '32FC1' else np.uint8).reshape(m.height, m.width)


bag = rosbag.Bag(sys.argv[1])
truth, model, removed, published = None, [], [], []
for topic, m, _ in bag.read_messages(['/livox/background_range_image', 'background_image', 'interpolated/removed',
                                      'interpolated/background_image']):
    if topic == '/livox/background_range_image':
        truth = image(m)
    elif topic == 'background_image':
        model.append(image(m))
    elif topic == 'interpolated/removed':
        removed.append(image(m))
    else:
        published.append(image(m))
if truth is None or not removed:
    sys.exit('no truth or no interpolator output in ' + sys.argv[1])
k = int(sys.argv[2]) if len(sys.argv) > 2 else len(removed) - 1
r, M, T = removed[k] > 0, model[k], truth
ret = lambda a: np.isfinite(a) & (a > 0)
both = r & ret(M) & ret(T)
right, nearer, farther = both & (np.abs(M - T) <= 0.05), both & (M < T - 0.05), both & (M > T + 0.05)
print('update %d of %d: removed %d px; model within 5 cm of the truth %d, nearer %d, farther %d, '
      'model without a return %d' % (k, len(removed), r.sum(), right.sum(), nearer.sum(), farther.sum(),
                                     (r & ~ret(M)).sum()))
for name, images in (('interpolated', published), ('model, unfilled', model)):
    err = np.concatenate([np.abs(a - T)[ret(a) & ret(T)] for a in images])
    print('whole image, %d updates, %s: MAE %.4f m, within 5 cm %.4f, %d px' %
          (len(images), name, err.mean(), (err <= 0.05).mean(), err.size))
if len(sys.argv) > 3:
    vis = np.repeat((np.clip(np.nan_to_num(T) / 20, 0, 1) * 80).astype(np.uint8)[..., None], 3, axis=2)
    vis[right], vis[nearer], vis[farther] = (0, 255, 0), (255, 0, 0), (0, 0, 255)
    with open(sys.argv[3], 'wb') as f:
        f.write(b'P6 %d %d 255\n' % (vis.shape[1], vis.shape[0]) + vis.tobytes())
