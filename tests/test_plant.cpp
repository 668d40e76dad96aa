#include <gtest/gtest.h>

#include "dyra/plant.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

TEST(Plant, RevoluteElbowMatchesRemark8) {
  const GeneralizedPlant p = make_manipulator_plant({});
  EXPECT_EQ(p.states(), 4);
  EXPECT_EQ(p.uncertainty.rows(), 4);  // w_M (2), w_Psi (2)
  EXPECT_EQ(p.uncertainty.cols(), 5);  // u (2), z_f, q' (2)
  Matrix a(4, 4);
  a << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_EQ(p.A11, a);
  Matrix b11 = Matrix::Zero(4, 4);
  b11(2, 0) = b11(3, 1) = b11(2, 2) = b11(3, 3) = 1;  // [0 0; I I]
  EXPECT_EQ(p.B11, b11);
  Matrix c11 = Matrix::Zero(5, 4);
  c11(3, 2) = c11(4, 3) = 1;  // q' into the last n rows, z_f row zero
  EXPECT_EQ(p.C11, c11);
  EXPECT_EQ(p.D13.topRows(2), Matrix(Matrix::Identity(2, 2)));
  EXPECT_TRUE(p.D13.bottomRows(3).isZero(0.0));
  EXPECT_EQ(p.C31.topRows(4), Matrix(Matrix::Identity(4, 4)));
  EXPECT_TRUE(p.C31.bottomRows(6).isZero(0.0));
  EXPECT_TRUE(p.D11.isZero(0.0));
  EXPECT_TRUE(p.D31.isZero(0.0));
}

TEST(Plant, GeneralStructureAddsPositions) {
  PlantOptions o;
  o.dof = 2;
  o.structure = Structure::kGeneral;
  const GeneralizedPlant p = make_manipulator_plant(o);
  EXPECT_EQ(p.uncertainty.psi_cols, 1 + 2 + 2);
  EXPECT_EQ(p.C11(3, 0), 1.0);
  EXPECT_EQ(p.C11(4, 1), 1.0);
  EXPECT_EQ(p.C11(5, 2), 1.0);
  EXPECT_EQ(p.C11(6, 3), 1.0);
}

TEST(Plant, P560SelectionsGiveA3x4PsiBlock) {
  PlantOptions o;
  o.dof = 6;
  o.psi_joints = {0, 1, 2};
  o.psi_velocities = {0, 1, 2};
  const GeneralizedPlant p = make_manipulator_plant(o);
  EXPECT_EQ(p.uncertainty.m_size, 6);
  EXPECT_EQ(p.uncertainty.psi_rows, 3);
  EXPECT_EQ(p.uncertainty.psi_cols, 4);
  EXPECT_EQ(p.B11.rows(), 12);
  EXPECT_EQ(p.B11.cols(), 9);
  EXPECT_EQ(p.B11.rightCols(3).bottomRows(6).topRows(3), Matrix(Matrix::Identity(3, 3)));
  EXPECT_TRUE(p.B11.rightCols(3).bottomRows(3).isZero(0.0));  // no w_Psi on joints 4-6
}

TEST(Plant, BadOptionsAreRejected) {
  PlantOptions o;
  o.psi_joints = {0, 2};
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("psi_joints"), std::string::npos);
  EXPECT_THROW(make_manipulator_plant(o), std::invalid_argument);
  o.psi_joints = {1, 1};
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.dof = 0;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(Plant, BlockChecks) {
  const UncertaintyStructure s{2, 2, 3};
  Matrix d = Matrix::Zero(4, 5);
  d(0, 0) = 0.5;
  d(3, 4) = -2.0;
  EXPECT_NO_THROW(check_block_diagonal(s, d));
  const BlockNorms n = block_norms(s, d);
  EXPECT_DOUBLE_EQ(n.m, 0.5);
  EXPECT_DOUBLE_EQ(n.psi, 2.0);
  d(0, 3) = 1e-3;
  EXPECT_THROW(check_block_diagonal(s, d), std::invalid_argument);
  EXPECT_THROW(check_block_diagonal(s, Matrix::Zero(4, 4)), std::invalid_argument);
}

TEST(Plant, StructureNamesRoundTrip) {
  for (Structure s : {Structure::kRevolute, Structure::kGeneral}) {
    Structure back;
    ASSERT_TRUE(from_string(to_string(s), &back));
    EXPECT_EQ(back, s);
  }
  Structure unused;
  EXPECT_FALSE(from_string("prismatic", &unused));
}

}  // namespace
}  // namespace dyra
