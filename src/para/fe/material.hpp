#pragma once
/// Membrane constitutive laws behind one interface (docs/formulation.md §2; the paper asks for "an
/// arbitrary constitutive equation"). Strains and stresses are in the element's natural
/// (curvilinear) coordinates, Voigt order e = [γ11, γ22, 2γ12], n = [n^11, n^22, n^12].
#include <memory>
#include <string_view>

#include "para/types.hpp"

namespace para {

class MembraneMaterial {
 public:
  virtual ~MembraneMaterial() = default;
  virtual std::string_view name() const = 0;
  /// Stress resultant n (N/m), tangent D = dn/de and strain energy per unit reference area
  /// (J/m²) at Green strain e, for the reference contravariant metric A^αβ.
  virtual double evaluate(const Mat2& A_contra, const Vec3& e, Vec3& n, Mat3& D) const = 0;
};

/// St Venant–Kirchhoff plane stress, integrated through the thickness h:
///   C^αβλμ = hEν/(1−ν²) A^αβ A^λμ + hE/(2(1+ν)) (A^αλ A^βμ + A^αμ A^βλ),  n^αβ = C^αβλμ γ_λμ,
///   energy ½ n^αβ γ_αβ.   (docs/formulation.md §2; paper Eq. 6)
class StVenantKirchhoff final : public MembraneMaterial {
 public:
  /// Throws InputError unless E > 0, −1 < ν < ½, h > 0 (all finite). `where` names the owner.
  StVenantKirchhoff(double youngs_modulus, double poisson_ratio, double thickness,
                    std::string_view where = "membrane material");
  std::string_view name() const override { return "stvk"; }
  double evaluate(const Mat2& A_contra, const Vec3& e, Vec3& n, Mat3& D) const override;
  /// The tangent D(A^αβ) in Voigt form (constant for this law).
  Mat3 tangent(const Mat2& A_contra) const;
  double youngs_modulus() const { return E_; }
  double poisson_ratio() const { return nu_; }
  double thickness() const { return h_; }

 private:
  double E_, nu_, h_;
};

}  // namespace para
