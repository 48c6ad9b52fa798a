#pragma once
// The lab's particle size distribution (the paper, sec. 2.4), put together one way for every user
// (validate-sizing, synth-lab, the loop's raw data): the lab sieve (4.75 mm) keeps the coarse
// fraction, which is weighed as a whole and photographed on a tray; the photo's fragments (their
// sieve sizes and masses) split the weighed mass over the classes at and above the lab sieve; the
// sieves below weigh the finer classes.
//
// One cut: a piece of sieve size s is retained on the lab sieve when s > lab sieve (a piece passes a
// sieve whose aperture is at least its size, as particle_psd and sim/ sieve), so the classes it can
// land in are those of aperture >= lab sieve. The two tests below are that one rule seen from the
// piece and from the class.
#include <vector>

#include "crushlab/imaging/sizing.hpp"

namespace crushlab::imaging {

inline constexpr double kLabSieveMm = 4.75;  // the lab sieves below, sizes optically above

// A piece of this sieve size is retained on the lab sieve (the coarse fraction).
inline bool retained_on_lab_sieve(double piece_sieve_mm, double lab_sieve_mm = kLabSieveMm) { return piece_sieve_mm > lab_sieve_mm; }
// A class of this aperture holds coarse pieces only (the pan's aperture is 0).
inline bool coarse_class(double aperture_mm, double lab_sieve_mm = kLabSieveMm) { return aperture_mm >= lab_sieve_mm; }

// The coarse fraction's weighed mass over the classes of `apertures` (mm, largest first; the result has
// one more entry, the pan), split as the photo's detected mass is: weighed_kg * retained_kg[k] / detected_kg.
// A fragment the photo measures below the lab sieve counts in the class retained on it: it was retained.
// All zero when the photo shows nothing.
std::vector<double> split_weighed_mass(const std::vector<Particle>& photo, const std::vector<double>& apertures, double weighed_kg,
                                       double lab_sieve_mm = kLabSieveMm);

// The lab's PSD in kg per class of `apertures` (mm, largest first) and the pan: the coarse classes
// (coarse_class) hold `coarse_weighed_kg` split by the photo (split_weighed_mass; zero where the
// photo shows nothing), the finer ones what the sieves weighed (`sieved_kg`,
// one entry per class and the pan; its coarse entries are not read: those pieces never reached the
// sieves below). Throws std::invalid_argument when sieved_kg has not apertures.size() + 1 entries.
std::vector<double> lab_psd_kg(const std::vector<double>& apertures, const std::vector<double>& sieved_kg, double coarse_weighed_kg,
                               const std::vector<Particle>& photo, double lab_sieve_mm = kLabSieveMm);

// Each class's share of the total (all zero when the total is not positive).
std::vector<double> mass_shares(const std::vector<double>& kg);

}  // namespace crushlab::imaging
