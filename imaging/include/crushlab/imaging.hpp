#pragma once
// crushlab::imaging — video size-detection with OpenCV: camera calibration, impact velocity from
// free-flight frames, fragment sizing (segmentation, watershed, ImageJ-style descriptors), PSD.
// It reads images and camera files only, so it works on real photos as on rendered ones.
#include "crushlab/imaging/calibration.hpp"
#include "crushlab/imaging/camera_model.hpp"
#include "crushlab/imaging/compare.hpp"
#include "crushlab/imaging/image_file.hpp"
#include "crushlab/imaging/lab_chain.hpp"
#include "crushlab/imaging/lab_psd.hpp"
#include "crushlab/imaging/size_command.hpp"
#include "crushlab/imaging/sizing.hpp"
#include "crushlab/imaging/velocity.hpp"
