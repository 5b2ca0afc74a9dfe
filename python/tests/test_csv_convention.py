"""The CSV checker (csv_convention.py) that the verification cases' ctest commands run on the folder
they wrote: it accepts the convention and refuses each header the verification programs wrote before
issue 17 item 7 (quoted verbatim from the old writers), a comment line, "[-]", a ragged row, a text
column without "[text]", "[see unit]" without a unit column, a missing file. The committed tables
(speed_accuracy's results, the thesis figure's profiles) must follow it too."""
import os
import subprocess
import sys

import pytest

import csv_convention
from csv_convention import strict_csv

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
CHECKER = os.path.join(HERE, "csv_convention.py")

# The old headers, one data row each (as the old code wrote them).
OLD = {
    "head_on.csv": "pair,e,method,rtol,e_measured,e_error,e_bound,tc_error,tc_bound,steps,rhs_evaluations,root_evaluations\n"
                   "equal,0.3,adams,1.0e-04,0.300000000000000,1e-8,1e-6,1e-9,1e-8,40,100,20\n",
    "oblique.csv": "case,integrator,component,value,reference,difference,tolerance\n"
                   "sphere_wall,cvode_adams,p0.vx,0.1,0.1,1e-9,1e-7\n",
    "rest_drop.csv": "case,integrator,check,value,allowed\nrest,cvode_adams,max |alpha/alpha_s - 1|,1e-5,1e-3\n",
    "rest_drop_series.csv": "case,integrator,t,overlap\nrest,cvode_adams,0.0,4.9e-7\n",
    "extremes.csv": "config,k1,e,mu,angle,integrator,knob,status,e_num,e_bound,dvt,dvt_bound,energy_ratio,energy_bound,"
                    "end_gap,steps,wall_s,message\npair1,1000,0.05,0,0,verlet,50,pass,0.05,1e-3,nan,nan,0.0025,1e-3,1e-4,99,0.001,\"\"\n",
    "speed_accuracy.csv": "case,integrator,setting,error,rhs_evaluations,root_evaluations,cost_evaluations,steps,jacobians,"
                          "reinitialisations,root_events,error_test_failures,convergence_failures,wall_seconds\n"
                          "a_head_on,symplectic_euler,5,1.560864e-02,11,0,11,11,0,0,0,0,0,9.910000e-07\n",
    "two_sphere_orders.csv": "study,pair,scheme,e_nominal [1],quantity,n_used [1],order [1],required [1],pass\n"
                             "walton,equal,velocity_verlet,0.9,e_error,100 200 400,2.0000,1.90,yes\n",
    "sphere_wall_headon.csv": "scheme,e_nominal [1],n [1],dt [s],tc_exact [s],e_mean [1],e_err_worst [1],e_err_bound [1],"
                              "tc_relerr_worst [1],tc_relerr_theory [1],e_diff_vs_pair_mstar_m [1],phases [1]\n"
                              "velocity_verlet,0.3,20,1e-6,2e-5,0.3,1e-3,2e-3,1e-3,2e-3,1e-12,10\n",
    "peers.csv": "case,quantity,value,reference,abs_diff,tolerance,result\na_head-on n=50,restitution,0.9,0.9,1e-4,4e-3,ok\n",
    "profile.csv": "y_lo_m,y_hi_m,y_centre_m,tested,n_sievedem,n_sievedem_se,n_lammps,n_lammps_se,"
                   "number_density_sievedem_per_m3,number_density_lammps_per_m3,T_sievedem_m2_s2,T_sievedem_se,"
                   "T_lammps_m2_s2,T_lammps_se,z_n,z_T\n0,0.01,0.005,1,3,0.1,3,0.1,3e4,3e4,1e-3,1e-4,1e-3,1e-4,0.1,0.2\n",
}

GOOD = ("integrator [text],rest_deviation [1],rest_allowed [1],drop_amplitude_change [1],drop_change_allowed [1],"
        "drop_lowest_overlap_ratio [1]\ncvode_adams,1.2e-05,1.0e-03,3.4e-04,1e-02,8.1e-01\n")
LONG = ("case [text],quantity [text],value [see unit],reference [see unit],abs_diff [see unit],tolerance [see unit],"
        "unit [text],result [text]\nb_test1 hertz,contact time vs Hertz,1e-5,1e-5,1e-9,1e-7,s,ok\n")

BROKEN = {
    "comment.csv": "# units: s\nt [s]\n0.1\n",
    "dash.csv": "t [s],e [-]\n0.1,0.9\n",
    "ragged.csv": "t [s],e [1]\n0.1,0.9,3\n",
    "text_unit.csv": "scheme [1],e [1]\nverlet,0.9\n",
    "twice.csv": "e [1],e [1]\n0.9,0.9\n",
    "see_unit_alone.csv": "quantity [text],value [see unit]\nrestitution,0.9\n",
}


def run_checker(capsys, *args):
    """The checker's command line, in-process: (exit status, stdout, stderr)."""
    rc = csv_convention.main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("name", sorted(OLD) + sorted(BROKEN))
def test_refuses_the_old_headers_and_broken_files(tmp_path, capsys, name):
    (tmp_path / name).write_text({**OLD, **BROKEN}[name])
    with pytest.raises(AssertionError, match=name):
        strict_csv(str(tmp_path / name))
    rc, _, err = run_checker(capsys, str(tmp_path))
    assert rc == 1 and name in err, (rc, err)


def test_accepts_the_convention_and_the_long_format(tmp_path, capsys):
    (tmp_path / "rest_drop.csv").write_text(GOOD)
    (tmp_path / "peers.csv").write_text(LONG)
    names, units, columns = strict_csv(str(tmp_path / "rest_drop.csv"))
    assert units["rest_deviation"] == "1" and columns["integrator"] == ["cvode_adams"]
    assert columns["drop_lowest_overlap_ratio"][0] == pytest.approx(0.81)
    names, units, columns = strict_csv(str(tmp_path / "peers.csv"))
    assert units["value"] == "see unit" and columns["unit"] == ["s"]
    rc, out, err = run_checker(capsys, str(tmp_path), "rest_drop.csv", "peers.csv")
    assert rc == 0 and "2 CSV file(s)" in out, err
    # the command line itself, as the ctest cases run it
    done = subprocess.run([sys.executable, CHECKER, str(tmp_path / "peers.csv")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr


def test_a_missing_file_fails(tmp_path, capsys):
    (tmp_path / "rest_drop.csv").write_text(GOOD)
    rc, _, err = run_checker(capsys, str(tmp_path), "rest_drop.csv", "gross_sliding.csv")
    assert rc == 1 and "gross_sliding.csv" in err, err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert run_checker(capsys, str(empty))[0] == 1
    assert run_checker(capsys)[0] == 2


@pytest.mark.parametrize("path", ["verification/speed_accuracy/results/speed_accuracy.csv",
                                  "verification/thesis/figures/case1_profiles.csv",
                                  "scenes/thesis-sieve-packing.csv"])
def test_committed_tables_are_strict(path):
    strict_csv(os.path.join(SOURCE, path))
