// Every code the engine shares with Python, in one place. The bindings export each table with
// its names (lcp_control._engine.SIGNALS, JOINT_CODES, ...), and Python reads them from there.
#pragma once

#include <array>
#include <utility>

namespace lcp {

// Feedback signals, as bits of a law's declared feedback.
enum Signal : unsigned { kX = 1, kQ = 2, kXDot = 4, kQDot = 8, kI = 16, kDI = 32 };
inline constexpr std::array<std::pair<const char *, unsigned>, 6> kSignalNames{
    {{"x", kX}, {"q", kQ}, {"x_dot", kXDot}, {"q_dot", kQDot}, {"i", kI}, {"di", kDI}}};

// Joint kinds of a serial arm, named by Pinocchio's short names.
enum JointCode : int {
  kRX,
  kRY,
  kRZ,
  kPX,
  kPY,
  kPZ,
  kRevoluteUnaligned,
  kPrismaticUnaligned,
  kRUBX,
  kRUBY,
  kRUBZ,
  kRevoluteUnboundedUnaligned
};
inline constexpr std::array<std::pair<const char *, int>, 12> kJointNames{
    {{"JointModelRX", kRX},
     {"JointModelRY", kRY},
     {"JointModelRZ", kRZ},
     {"JointModelPX", kPX},
     {"JointModelPY", kPY},
     {"JointModelPZ", kPZ},
     {"JointModelRevoluteUnaligned", kRevoluteUnaligned},
     {"JointModelPrismaticUnaligned", kPrismaticUnaligned},
     {"JointModelRUBX", kRUBX},
     {"JointModelRUBY", kRUBY},
     {"JointModelRUBZ", kRUBZ},
     {"JointModelRevoluteUnboundedUnaligned", kRevoluteUnboundedUnaligned}}};

// The compiled laws (Python's TaskSpaceLaw with u_r = 0, LegendreRobustLaw,
// ConventionalRobustLaw), and the adapter for a law written in Python (python/python_law.hpp), by
// the code of a law's dict (python/law_spec.cpp).
enum LawKind : int { kNoRobust = 0, kLegendreRobust = 1, kConventionalRobust = 2, kPython = 3 };

// The inputs the engine computes for a Python law that declares them (python/python_law.hpp).
enum Provided : unsigned { kJacobian = 1, kError = 2, kMu = 4, kRateCommand = 8 };
inline constexpr std::array<std::pair<const char *, unsigned>, 4> kProvidedNames{
    {{"jacobian", kJacobian}, {"error", kError}, {"mu", kMu}, {"rate_command", kRateCommand}}};
inline constexpr std::array<std::pair<const char *, int>, 4> kLawNames{
    {{"no-robust", kNoRobust},
     {"legendre-robust", kLegendreRobust},
     {"conventional-robust", kConventionalRobust},
     {"python", kPython}}};

// Adaptation of P̂ (eq. 18) and the leakage extensions of the paper's law.
enum Leakage : int { kNoLeakage = 0, kSigma = 1, kEModification = 2, kProjection = 3 };
inline constexpr std::array<std::pair<const char *, int>, 4> kLeakageNames{
    {{"none", kNoLeakage},
     {"sigma", kSigma},
     {"e-mod", kEModification},
     {"projection", kProjection}}};

// Rate estimators of Ẋ, q̇ and İ_a.
enum Estimator : int { kIdeal = 0, kDirty = 1, kDifference = 2 };
inline constexpr std::array<std::pair<const char *, int>, 3> kEstimatorNames{
    {{"ideal", kIdeal}, {"dirty", kDirty}, {"difference", kDifference}}};

// Why a run stopped early: what became non-finite (bits: q, a segment of the integrated state
// (state_layout.hpp), or the law's voltage), or a joint far outside its limits.
enum Failure : int { kRunning = 0, kNonFinite = 1, kOutsideLimits = 2 };
enum NonFinite : int {
  kBadQ = 1,
  kBadQDot = 2,
  kBadCurrent = 4,
  kBadLawState = 8,
  kBadDriveState = 16,
  kBadSensorFilter = 32,
  kBadEstimator = 64,
  kBadVoltage = 128
};
inline constexpr std::array<std::pair<const char *, int>, 8> kNonFiniteNames{
    {{"q", kBadQ},
     {"q_dot", kBadQDot},
     {"current", kBadCurrent},
     {"law state", kBadLawState},
     {"drive state", kBadDriveState},
     {"sensor filter state", kBadSensorFilter},
     {"estimator state", kBadEstimator},
     {"voltage of the law", kBadVoltage}}};

// The power terms of the energy balance a drive integrates (drive.hpp), in the order of the
// drive state; Python matches them to lcp_control.drive.ENERGY_TERMS by name. [J] integrated.
enum EnergyTerm : int { kInputEnergy, kResistiveEnergy, kViscousEnergy, kFrictionEnergy };
inline constexpr std::array<std::pair<const char *, int>, 4> kEnergyTermNames{
    {{"input_J", kInputEnergy},
     {"resistive_J", kResistiveEnergy},
     {"viscous_J", kViscousEnergy},
     {"friction_J", kFrictionEnergy}}};

}  // namespace lcp
