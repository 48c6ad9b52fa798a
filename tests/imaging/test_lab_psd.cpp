// The lab PSD (imaging/lab_psd.hpp): one cut for pieces and classes, the weighed coarse fraction split
// by the photo, the finer classes as sieved.
#include <gtest/gtest.h>

#include <random>

#include "crushlab/imaging/lab_psd.hpp"

using namespace crushlab::imaging;

namespace {
Particle piece(double sieve_mm, double mass_kg) {
  Particle p;
  p.sieve_mm = sieve_mm;
  p.mass_kg = mass_kg;
  return p;
}
const std::vector<double> kApertures{9.5, 4.75, 2.36, 1.18};  // and the pan
}  // namespace

// Seen from the piece and from the class the cut is the same: every piece the rule calls coarse lands
// (by particle_psd's sieving, independent of the rule) in a class the rule calls coarse, and every
// other piece in a finer one — including pieces at the apertures themselves.
TEST(Imaging_LabPsd, PieceAndClassCutsAgreeOnEverySieveSize) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> size(0.1, 20.0);
  std::vector<double> sizes{4.75, std::nextafter(4.75, 10.0), std::nextafter(4.75, 0.0), 9.5, 2.36, 1.18, 0.0};
  for (int k = 0; k < 2000; ++k) sizes.push_back(size(rng));
  for (double s : sizes) {
    const Psd psd = particle_psd({piece(s, 1.0)}, kApertures);
    size_t cls = 0;
    while (psd.retained_kg[cls] == 0.0) ++cls;
    const double aperture = cls < kApertures.size() ? kApertures[cls] : 0.0;
    EXPECT_EQ(retained_on_lab_sieve(s), coarse_class(aperture)) << "piece " << s << " mm in the class of " << aperture << " mm";
  }
  EXPECT_FALSE(retained_on_lab_sieve(4.75));  // it passes the 4.75 mm sieve
  EXPECT_TRUE(coarse_class(4.75));
  EXPECT_FALSE(coarse_class(0.0));            // the pan
}

TEST(Imaging_LabPsd, WeighedCoarseMassIsSplitByThePhotoAndFineClassesAreSieved) {
  // The photo: 3 g over 9.5 mm, 1 g between 4.75 and 9.5 and a piece it measures at 4 mm (it was
  // retained on the lab sieve, so it counts in the 4.75 mm class): detected 3 + 1 + 1 = 5 g.
  const std::vector<Particle> photo{piece(12.0, 3e-3), piece(6.0, 1e-3), piece(4.0, 1e-3)};
  const double weighed = 10e-3;  // the scale says 10 g
  // The sieves: their coarse entries are not read (those pieces never reached the sieves below).
  const std::vector<double> sieved{99.0, 99.0, 2e-3, 1e-3, 0.5e-3};
  const std::vector<double> kg = lab_psd_kg(kApertures, sieved, weighed, photo);
  ASSERT_EQ(kg.size(), 5u);
  EXPECT_DOUBLE_EQ(kg[0], weighed * 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(kg[1], weighed * 2.0 / 5.0);
  EXPECT_EQ(kg[2], 2e-3);
  EXPECT_EQ(kg[3], 1e-3);
  EXPECT_EQ(kg[4], 0.5e-3);
  const std::vector<double> w = mass_shares(kg);
  double sum = 0.0;
  for (double x : w) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(w[2], 2e-3 / 13.5e-3);
  // Nothing on the photo: the coarse classes are empty, whatever was weighed.
  const std::vector<double> none = lab_psd_kg(kApertures, sieved, weighed, {});
  EXPECT_EQ(none[0], 0.0);
  EXPECT_EQ(none[1], 0.0);
  EXPECT_EQ(none[2], 2e-3);
  EXPECT_EQ(mass_shares({0.0, 0.0}), (std::vector<double>{0.0, 0.0}));
  EXPECT_THROW(lab_psd_kg(kApertures, {1.0, 2.0}, weighed, photo), std::invalid_argument);
}
