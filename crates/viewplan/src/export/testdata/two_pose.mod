MODULE ViewplanInspection
  ! viewplan: 2 poses of two_pose/plan.json, cell test-arm
  ! joints shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint in degrees; times in seconds
  CONST jointtarget vp_home := [[0.000000,0.000000,0.000000,0.000000,0.000000,0.000000],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST jointtarget vp_step1 := [[57.295780,0.000000,0.000000,0.000000,0.000000,0.000000],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST jointtarget vp_via1 := [[57.295780,28.647890,0.000000,0.000000,0.000000,0.000000],[9E9,9E9,9E9,9E9,9E9,9E9]];
  CONST jointtarget vp_step2 := [[57.295780,28.647890,-28.647890,0.000000,0.000000,0.000000],[9E9,9E9,9E9,9E9,9E9,9E9]];

  PROC main()
    ! start at home at a moderate speed
    MoveAbsJ vp_home\NoEOffs, v200, fine, tool0;
    ! step 1 of 2
    MoveAbsJ vp_step1\NoEOffs, v1000\T:=2.500000, fine, tool0;
    WaitTime 0.700000;
    MoveAbsJ vp_via1\NoEOffs, v1000\T:=1.500000, fine, tool0;
    ! step 2 of 2
    MoveAbsJ vp_step2\NoEOffs, v1000\T:=1.500000, fine, tool0;
    WaitTime 0.700000;
    ! back home
    MoveAbsJ vp_home\NoEOffs, v1000\T:=2.500000, fine, tool0;
  ENDPROC
ENDMODULE
