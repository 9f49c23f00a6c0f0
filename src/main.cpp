// gfdmix executable: initialise PETSc, run the case the options describe, finalise.
#include <gfdmix/app/simulation.hpp>

static const char help[] = "gfdmix: meshless GFD solver for incompressible fluid-solid mixtures.\n"
                           "  mpirun -n 2 gfdmix -options_file cases/cavity_single_re1000.opts [-re 1000 -dx 0.05 -t_end 60 ...]\n"
                           "Case options: -scene -re -dx -h_factor -t_end -output_interval -max_steps -dt -cfl -output_dir -shift_coeff\n"
                           "Continue a run from its newest snapshot: -restart <output_dir> (or a snapshot file).\n"
                           "PPE solver options take the prefix -ppe_ (e.g. -ppe_ksp_type, -ppe_pc_type gamg, -ppe_ksp_monitor).\n";

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  {
    gfdmix::Simulation<2> sim;
    PetscBool help;
    PetscCall(sim.setUp(PETSC_COMM_WORLD));
    PetscCall(PetscOptionsHasHelp(nullptr, &help));
    if (!help) PetscCall(sim.run()); // -help lists the options of the case and stops
    PetscCall(sim.destroy());
  }
  PetscCall(PetscFinalize());
  return 0;
}
