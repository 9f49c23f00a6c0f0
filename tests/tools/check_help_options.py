#!/usr/bin/python3
"""-help and docs/options.md list the same gfdmix options.

Runs `gfdmix -help -max_steps 0` and compares the options it prints with the manual page name
"gfdmix" with the options in the tables of docs/options.md. PETSc's own options (KSP/PC under a
prefix, -log_view, -options_left) are documented there too but are not gfdmix's, so they are left out
of the second direction.

    check_help_options.py <gfdmix binary> <docs/options.md> <scratch folder>
"""
import os
import re
import subprocess
import sys


def main(exe, doc, scratch):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = subprocess.run([exe, "-help", "-max_steps", "0", "-output_dir", scratch], capture_output=True, text=True,
                         env=env, check=True).stdout
    helped = set(re.findall(r"^\s+(-[A-Za-z0-9_]+)\b.*\(gfdmix\)\s*$", out, re.M))
    documented = set(re.findall(r"^\| `(-[A-Za-z0-9_]+)`", open(doc).read(), re.M))
    petsc = {o for o in documented if re.search(r"_(ksp|pc)_", o) or o in ("-log_view", "-options_left")}
    undocumented = sorted(helped - documented)
    unlisted = sorted(documented - petsc - helped)
    print(f"{len(helped)} gfdmix options in -help, {len(documented)} options in {doc}")
    if undocumented:
        print("in -help but not in the manual:", " ".join(undocumented))
    if unlisted:
        print("in the manual but not in -help:", " ".join(unlisted))
    return 1 if undocumented or unlisted else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
