// dgkit::photo importer of the PhotoModeler text export that DBAT reads ("Bundle Soln" files,
// DBAT's loadpm), and of DBAT's control-point file (docs/photo.md §2, "PhotoModeler export").
//
// Conventions assumed (the export carries no units or axis names; these are the ones DBAT applies
// when it reads the file, code/file/loadpm.m and code/misc/prob2dbatstruct.m):
// - lengths in the image in mm, in the object in the object frame's unit (m), angles in degrees;
// - marked points in pixels, (0, 0) the top-left corner of the image (not the centre of the first
//   pixel), x right, rows down; dgkit's pixel = PhotoModeler's − 0.5 in both axes;
// - principal point (xp, yp) in mm from the top-left corner, y down; dgkit's pp_mm is from the
//   image centre with y up: (xp − xs/2, ys/2 − yp), xs × ys the format size in mm;
// - pixel size = format size / image size (line 2 of the export holds the image size in pixels);
// - K1 K2 K3 P1 P2 are a correction added to the measured coordinates (Australis form), the same
//   numbers as dgkit's (P2 keeps its sign although the image y flips — checked: DBAT's σ0 on its
//   `prague2016/cam` block is reproduced to 6 digits with these signs and only with them);
//   B1 = B2 = 0 (PhotoModeler has no affinity terms);
// - camera stations: X Y Z, then κ φ ω in degrees; the rotation is dgkit's ω φ κ
//   (R_c_m = Rx(ω)·Ry(φ)·Rz(κ)) — DBAT's pm_eulerrotmat with sequence 'xyz';
// - a mark point's σ (the mean of the last two columns) in pixels; if any mark has σ 0 (smart
//   points), every mark gets 1 px, as in DBAT.
#pragma once

#include <string>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/photo/camera.hpp"
#include "dgkit/photo/files.hpp"

namespace dgkit::photo {

struct PhotoModelerBlock {
  std::string title;
  Camera camera;                        // one camera for all images (a second one is an error)
  std::vector<Eop> eops;                // the stations as exported (initial values)
  std::vector<ObjectPoint> points;      // control points (gcp, with their σ) and other points
  std::vector<ImageObservation> marks;  // image_id = the image's file name without directories
  // Marks of points missing from the object-point list: not imported (DBAT drops them too),
  // listed here as "image point (line N)".
  std::vector<std::string> dropped_marks;
};

// Errors name the file and the line: a missing section, a short or non-numeric row, a mark on an
// unknown image, images with different cameras, no image size.
Result<PhotoModelerBlock> ReadPhotoModelerExport(const std::string& path);

// DBAT's control-point file (`# Id, Name, X, Y, Z, sigmaX, sigmaY, sigmaZ`, comma separated):
// the control points of `block` take these σ, and these positions shifted by the mean offset
// between the export's control points and the file's (the file may be in a national grid, the
// export in a local frame; DBAT's prague2016_pm demo does the same). Every control point of the
// export must be in the file. Returns the mean offset added (export − file), m.
Result<Eigen::Vector3d> ApplyDbatControlFile(const std::string& path, PhotoModelerBlock* block);

}  // namespace dgkit::photo
