#!/usr/bin/env python3
"""A COLMAP database (pycolmap, PyPI) of a `cib export --colmap` model, with pose priors.

    colmap_database.py MODEL_DIR DATABASE.db

Writes the model's camera, rig, frames and images into a new database and, for every image, a pose
prior (COLMAP >= 3.11) whose position is the image's adjusted projection centre, in the object frame
(CARTESIAN, metres; covariance unknown). COLMAP's pose-prior mapper, `colmap image_registrator` and
the dense pipeline then start from our geometry. Exit 2 if the model cannot be read or the database
exists already.
"""
import os
import sys

import pycolmap


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    model, path = sys.argv[1], sys.argv[2]
    if os.path.exists(path):
        print("colmap_database: %s exists already" % path, file=sys.stderr)
        return 2
    try:
        rec = pycolmap.Reconstruction(model)
    except Exception as e:  # pycolmap raises its own types
        print("colmap_database: %s: cannot be read by pycolmap: %s" % (model, e), file=sys.stderr)
        return 2
    db = pycolmap.Database.open(path)
    for camera in rec.cameras.values():
        db.write_camera(camera, use_camera_id=True)
    for rig in rec.rigs.values():
        db.write_rig(rig, use_rig_id=True)
    for frame in rec.frames.values():
        db.write_frame(frame, use_frame_id=True)
    for image in rec.images.values():
        db.write_image(image, use_image_id=True)
        db.write_pose_prior(pycolmap.PosePrior(position=image.projection_center(),
                                               coordinate_system=pycolmap.PosePriorCoordinateSystem.CARTESIAN,
                                               corr_data_id=image.data_id))
    n = db.num_pose_priors()
    db.close()
    print("wrote %d images with their pose priors to %s" % (n, path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
