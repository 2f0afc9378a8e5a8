/* The hand-written generic-interface library of tests/mfront_fake.rs and
   tests/mgis_fake.rs (see tests/fake_common/mod.rs). */
#include <string.h>
#include <math.h>
typedef struct { const double* g; double* f; const double* rho; const double* mp;
                 double* isv; double* se; double* de; const double* esv; } State;
typedef struct { const double* g; const double* f; const double* rho; const double* mp;
                 const double* isv; const double* se; const double* de; const double* esv; } InitialState;
typedef struct { char* msg; double dt; double* K; double* rdt; double* c;
                 InitialState s0; State s1; } Data;

const char* Fake_mfront_ept = "Fake";
const char* Fake_tfel_version = "test-1.0";
const char* Fake_mfront_interface = "Generic";
const char* Fake_author = "nspfem tests";
unsigned short Fake_mfront_mkt = 1;
unsigned short Fake_api_version = 1;
unsigned short Fake_BehaviourType = 1;
unsigned short Fake_BehaviourKinematic = 1;
unsigned short Fake_SymmetryType = 0;
unsigned short Fake_ElasticSymmetryType = 0;
unsigned short Fake_nModellingHypotheses = 2;
const char* Fake_ModellingHypotheses[2] = {"PlaneStrain", "Tridimensional"};
unsigned short Fake_nGradients = 1;
const char* Fake_Gradients[1] = {"Strain"};
int Fake_GradientsTypes[1] = {1};
unsigned short Fake_nThermodynamicForces = 1;
const char* Fake_ThermodynamicForces[1] = {"Stress"};
int Fake_ThermodynamicForcesTypes[1] = {1};
unsigned short Fake_nTangentOperatorBlocks = 2;
const char* Fake_TangentOperatorBlocks[2] = {"Stress", "Strain"};
unsigned short Fake_nMaterialProperties = 1;
const char* Fake_MaterialProperties[1] = {"Stiffness"};
unsigned short Fake_nInternalStateVariables = 1;
const char* Fake_InternalStateVariables[1] = {"Count"};
int Fake_InternalStateVariablesTypes[1] = {0};
unsigned short Fake_nExternalStateVariables = 0;
const char* const* Fake_ExternalStateVariables = 0;
const int* Fake_ExternalStateVariablesTypes = 0;
unsigned short Fake_requiresStiffnessTensor = 0;
unsigned short Fake_requiresThermalExpansionCoefficientTensor = 0;
unsigned short Fake_TemperatureRemovedFromExternalStateVariables = 1;
unsigned short Fake_ComputesInternalEnergy = 0;
unsigned short Fake_ComputesDissipatedEnergy = 0;
unsigned short Fake_nParameters = 2;
const char* Fake_Parameters[2] = {"limit", "mode"};
int Fake_ParametersTypes[2] = {0, 2};
double Fake_limit_ParameterDefaultValue = 1e-2;
unsigned short Fake_mode_ParameterDefaultValue = 0;

static double limit = 1e-2;
static unsigned short mode = 0;
int Fake_setParameter(const char* n, double v) {
  if (strcmp(n, "limit") == 0) { limit = v; return 1; }
  return 0;
}
int Fake_setUnsignedShortParameter(const char* n, unsigned short v) {
  if (strcmp(n, "mode") == 0) { mode = v; return 1; }
  return 0;
}

int Fake_PlaneStrain(Data* d) {
  const double k = d->s1.mp[0];
  int i;
  if (d->K[0] > 50) { *(d->c) = 123.0; }
  if (d->s1.esv[0] != 293.15) { strcpy(d->msg, "unexpected temperature"); return -1; }
  if (mode == 1) { strcpy(d->msg, "always failing"); *(d->rdt) = 0.5; return -1; }
  if (mode == 2) { d->s1.f[0] = NAN; d->s1.isv[0] = d->s0.isv[0] + 1; return 1; }
  for (i = 0; i != 4; ++i) {
    if (fabs(d->s1.g[i] - d->s0.g[i]) > limit) {
      strcpy(d->msg, "increment too large");
      *(d->rdt) = 0.25;
      return -1;
    }
  }
  for (i = 0; i != 4; ++i) {
    d->s1.f[i] = d->s0.f[i] + k * (d->s1.g[i] - d->s0.g[i]);
  }
  d->s1.isv[0] = d->s0.isv[0] + 1;
  {
    const double r = d->K[0] > 50 ? d->K[0] - 100 : d->K[0];
    if (r > 0.5) {
      for (i = 0; i != 16; ++i) { d->K[i] = (i % 5 == 0) ? k : 0.0; }
    }
  }
  if (*(d->rdt) > 2) { *(d->rdt) = 2; }
  return 1;
}

const char* Fake2_mfront_ept = "Fake2";
unsigned short Fake2_mfront_mkt = 1;
unsigned short Fake2_api_version = 2;
unsigned short Fake2_BehaviourType = 1;
unsigned short Fake2_BehaviourKinematic = 1;
