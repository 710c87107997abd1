#!/usr/bin/python3
# OpenCV reads autocal's exports: the tips a calibrated rig predicts
# (`autocal predict` on its result with rig.tip_radius removed, so each is
# the point's projection, not the ball's centroid) against cv2.projectPoints
# (cv2.fisheye.projectPoints for an equidistant camera) with the exported
# <camera>_camera.yaml (K and the model's distortion coefficients) and
# camera_poses.yaml (`autocal export --head-angles`: rvec, tvec at those
# head angles), over the rows of the predictions at those angles.
# Usage: bench/opencv_reads.py PREDICTIONS.csv EXPORT_DIR
# (docs/ACCURACY.md, "The rational head, end to end", has the commands.)
import csv, sys, numpy as np, cv2
pred, exp = sys.argv[1], sys.argv[2]
poses = cv2.FileStorage(exp + '/camera_poses.yaml', cv2.FILE_STORAGE_READ)
cr, cl = poses.getNode('cam_right').real(), poses.getNode('cam_left').real()
worst, n = 0.0, 0
for cam in ('left', 'right'):
    fs = cv2.FileStorage(exp + '/%s_camera.yaml' % cam, cv2.FILE_STORAGE_READ)
    K, D = fs.getNode('camera_matrix').mat(), fs.getNode('distortion_coefficients').mat()
    model = fs.getNode('camera_model').string()
    rvec, tvec = poses.getNode(cam + '_rvec').mat(), poses.getNode(cam + '_tvec').mat()
    for r in csv.DictReader(open(pred)):
        if abs(float(r['cam_right']) - cr) > 1e-9 or abs(float(r['cam_left']) - cl) > 1e-9: continue
        X = np.array([[float(r['tip_x']), float(r['tip_y']), float(r['tip_z'])]])
        if model == 'equidistant':
            uv, _ = cv2.fisheye.projectPoints(X.reshape(1, 1, 3), rvec, tvec, K, D)
        else:
            uv, _ = cv2.projectPoints(X, rvec, tvec, K, D)
        e = np.hypot(uv.ravel()[0] - float(r['u_' + cam]), uv.ravel()[1] - float(r['v_' + cam]))
        worst, n = max(worst, e), n + 1
    print(cam, model, 'distortion coefficients', D.size)
print('%d projections, worst difference %.3g px' % (n, worst))
