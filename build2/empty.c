typedef int hbsim_empty_unit;
