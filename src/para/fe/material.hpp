#pragma once
/// Membrane constitutive laws behind one interface (docs/formulation.md §2; the paper asks for "an
/// arbitrary constitutive equation"). Strains and stresses are in the element's natural
/// (curvilinear) coordinates, Voigt order e = [γ11, γ22, 2γ12], n = [n^11, n^22, n^12].
#include <memory>
#include <string_view>
#include <vector>

#include "para/types.hpp"

namespace para {

class MembraneMaterial {
 public:
  virtual ~MembraneMaterial() = default;
  virtual std::string_view name() const = 0;
  /// Stress resultant n (N/m), tangent D = dn/de and strain energy per unit reference area
  /// (J/m²) at Green strain e, for the reference contravariant metric A^αβ (n and D must not alias
  /// A^αβ or e). D must be symmetric (the Hessian of the energy): the membrane elements compute
  /// the upper triangle of Bᵀ D B and mirror it.
  virtual double evaluate(const Mat2& A_contra, const Vec3& e, Vec3& n, Mat3& D) const = 0;
  /// The stress resultant and energy alone (the residual's path, which needs no D): the n and
  /// energy of evaluate() bit for bit, so that a residual with its tangent and one without agree
  /// (in the portable build; PARA_NATIVE's FMA contraction may fuse the two paths differently).
  virtual double stress(const Mat2& A_contra, const Vec3& e, Vec3& n) const {
    Mat3 D;
    return evaluate(A_contra, e, n, D);
  }
  /// The law's own state at e, 0 taut, 1 wrinkled, 2 slack, or −1 if it has none (then the
  /// outputs flag the state from the principal stresses).
  virtual int state_code(const Mat2& A_contra, const Vec3& e) const {
    (void)A_contra, (void)e;
    return -1;
  }
  /// Whether W is one quadratic form of e on the whole segment from e_a to e_b: then the discrete
  /// gradient is n((e_a + e_b)/2) exactly (membrane_discrete_gradient skips its secant
  /// correction, which there is zero plus round-off divided by |e_b − e_a|²).
  virtual bool quadratic_between(const Mat2& A_contra, const Vec3& ea, const Vec3& eb) const {
    (void)A_contra, (void)ea, (void)eb;
    return false;
  }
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
  double stress(const Mat2& A_contra, const Vec3& e, Vec3& n) const override;
  bool quadratic_between(const Mat2&, const Vec3&, const Vec3&) const override { return true; }
  double youngs_modulus() const { return E_; }
  double poisson_ratio() const { return nu_; }
  double thickness() const { return h_; }
  double lambda_h() const { return lambda_h_; }  ///< hEν/(1−ν²)
  double mu_h() const { return mu_h_; }          ///< hE/(2(1+ν))

 private:
  /// The tangent D(A^αβ) in Voigt form (constant in e for this law), written into D: its six
  /// distinct entries in closed form (20 operations).
  void fill_tangent(const Mat2& A_contra, Mat3& D) const;
  double E_, nu_, h_;
  double lambda_h_, mu_h_;  ///< hEν/(1−ν²) and hE/(2(1+ν))
};

/// Tension-field (wrinkling) membrane: Pipkin's relaxed energy of the St Venant–Kirchhoff law
/// (docs/formulation.md §2.1; A. C. Pipkin, IMA J. Appl. Math. 36 (1986) 85–99; the same stress
/// as the mixed stress–strain criterion of Roddeman et al., J. Appl. Mech. 54 (1987) 884–892, and
/// Kang & Im, Comput. Methods Appl. Mech. Eng. 141 (1997) 1–13). With the principal Green strains
/// E1 ≥ E2 (eigenvalues of γ^α_β = A^αλ γ_λβ), k = hE/(1−ν²) and ⟨x⟩ = max(x, 0):
///   W = ½ hE ⟨E1⟩² + ½ k ⟨E2 + ν E1⟩²,
/// which is the SVK energy ½ k (E1² + E2² + 2ν E1 E2) when taut (E2 + ν E1 > 0, i.e. both
/// principal stresses > 0), the uniaxial ½ hE E1² when wrinkled (E1 > 0 ≥ E2 + ν E1: the minor
/// stress vanishes, the wrinkling strain E2 + ν E1 ≤ 0 is removed) and 0 when slack (E1 ≤ 0).
/// n = ∂W/∂e is continuous (W is C¹); the tangent D = ∂²W/∂e² jumps across the state boundaries.
/// Wrinkled, with I1 = γ^α_α, I2 = det γ^α_β, r = ½(E1 − E2) = √(¼ I1² − I2) ≥ ½(1+ν) E1 > 0:
///   n = hE E1 ∂E1/∂e,  D = hE (∂E1/∂e ⊗ ∂E1/∂e + E1 ∂²E1/∂e²),  E1 = ½ I1 + r,
/// all in closed form (no eigenvector derivative singularity: r never vanishes there).
/// Why this formulation: being an energy, the stress, the tangent and the energy the ledger uses
/// are one function and its derivatives, exact in all three states; the state is decided by the
/// strain alone (no iteration for the wrinkle direction, which for an isotropic law is the minor
/// principal strain direction). A residual stiffness ρ ∈ [0, 1) optionally keeps a fraction of
/// the SVK energy in compression, W_ρ = (1 − ρ) W + ρ W_SVK (a regularisation of the slack and
/// wrinkled states: their tangent is ρ D_SVK instead of singular).
class TensionFieldMembrane final : public MembraneMaterial {
 public:
  enum class State : int { taut = 0, wrinkled = 1, slack = 2 };
  /// Throws InputError unless E > 0, −1 < ν < ½, h > 0 and 0 ≤ ρ < 1 (all finite).
  TensionFieldMembrane(double youngs_modulus, double poisson_ratio, double thickness,
                       double residual_stiffness = 0, std::string_view where = "membrane material");
  std::string_view name() const override { return "tension_field"; }
  double evaluate(const Mat2& A_contra, const Vec3& e, Vec3& n, Mat3& D) const override;
  double stress(const Mat2& A_contra, const Vec3& e, Vec3& n) const override;
  /// The state at Green strain e (taut: E2 + ν E1 > 0; slack: E1 ≤ 0; else wrinkled).
  State state(const Mat2& A_contra, const Vec3& e) const;
  int state_code(const Mat2& A_contra, const Vec3& e) const override {
    return static_cast<int>(state(A_contra, e));
  }
  /// Both ends taut, or both slack: the taut set (both principal stresses > 0) and the slack set
  /// (E1 ≤ 0) are convex cones on which W is W_SVK, resp. ρ W_SVK.
  bool quadratic_between(const Mat2& A_contra, const Vec3& ea, const Vec3& eb) const override {
    const State a = state(A_contra, ea);
    return a != State::wrinkled && a == state(A_contra, eb);
  }
  double residual_stiffness() const { return rho_; }
  const StVenantKirchhoff& taut_law() const { return svk_; }

 private:
  /// n, W and (if D is not null) D: evaluate() and stress() in one body.
  double respond(const Mat2& A_contra, const Vec3& e, Vec3& n, Mat3* D) const;
  StVenantKirchhoff svk_;
  double rho_;
};

/// Principal Green strains E1 ≥ E2 at e (the eigenvalues of γ^α_β).
void principal_green_strains(const Mat2& A_contra, const Vec3& e, double& E1, double& E2);

/// Names of the membrane laws a scene or problem may select ("svk", "tension_field").
const std::vector<std::string_view>& membrane_law_names();

/// The law `law` (one of membrane_law_names()) with E, ν, h and, for "tension_field", the
/// residual stiffness ρ (must be 0 for "svk"). Throws InputError naming `where` otherwise.
std::shared_ptr<const MembraneMaterial> make_membrane_law(std::string_view law, double youngs_modulus,
                                                          double poisson_ratio, double thickness,
                                                          double residual_stiffness, std::string_view where);

}  // namespace para
