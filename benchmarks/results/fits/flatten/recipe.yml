format: cloth_servo_suite.recipe/1
tasks:
  ClothFlatten-v0:
    method: how
    goal_mode: single
    camera: wide
    env: {}
    dictionary:
      kmeans_dims: 64
      seeds: 0-19
      pairs: final
      n_pairs: 5000
      n_words: 300
    params:
      gain: 4.274609698262146
      hold_converged: false
provenance:
  task: ClothFlatten-v0
  task_env: {}
  search_space:
  - name: goal_mode
    where: recipe
    choices:
    - single
    - sequence
    low: null
    high: null
    log: false
    when: []
    meaning: the goal mode (the task's modes only)
  - name: camera
    where: recipe
    choices:
    - main
    - wide
    low: null
    high: null
    log: false
    when: []
    meaning: the camera of the demonstrations and the servo
  - name: demos
    where: dictionary
    choices:
    - 20
    - 60
    low: null
    high: null
    log: false
    when: []
    meaning: expert demonstrations (seeds 0..demos-1)
  - name: pairs
    where: dictionary
    choices:
    - random
    - final
    - next
    low: null
    high: null
    log: false
    when: []
    meaning: which frames make a word sample
  - name: n_pairs
    where: dictionary
    choices:
    - 5000
    - 15000
    low: null
    high: null
    log: false
    when: []
    meaning: frame pairs sampled
  - name: n_words
    where: dictionary
    choices:
    - 100
    - 300
    - 500
    low: null
    high: null
    log: false
    when: []
    meaning: words of the dictionary
  - name: gain
    where: params
    choices: []
    low: 0.5
    high: 8.0
    log: true
    when: []
    meaning: the servo's gain (1/s)
  - name: stall_speed
    where: params
    choices: []
    low: 0.25
    high: 1.0
    log: true
    when:
    - sequence
    meaning: 'the share of a goal''s first-step speed below which a sequence may move
      on (1: off)'
  - name: hold_converged
    where: params
    choices:
    - false
    - true
    low: null
    high: null
    log: false
    when: []
    meaning: hold still once converged on the last goal
  - name: intermediate_goals
    where: env
    choices:
    - carried
    - lifted+carried
    low: null
    high: null
    log: false
    when:
    - sequence
    meaning: the lay-down's goals before the final one ('+' joins the stages)
  - name: carried_overshoot
    where: env
    choices: []
    low: 0.8
    high: 1.6
    log: false
    when:
    - sequence
    meaning: how far beyond the goal the carried goal holds the edge (cloth lengths)
  kmeans_dims: 64
  validation_seeds:
  - 500
  - 501
  - 502
  - 503
  - 504
  - 505
  - 506
  - 507
  - 508
  - 509
  - 510
  - 511
  - 512
  - 513
  - 514
  - 515
  - 516
  - 517
  - 518
  - 519
  dictionary_seeds:
  - 0
  - 1
  conditions:
  - name: default
  settings:
    trials: 60
    timeout_min: 36.0
    seed: 0
    startup_trials: 5
    validation_seeds:
    - 500
    - 501
    - 502
    - 503
    - 504
    - 505
    - 506
    - 507
    - 508
    - 509
    - 510
    - 511
    - 512
    - 513
    - 514
    - 515
    - 516
    - 517
    - 518
    - 519
    batch: 5
    dictionary_seeds:
    - 0
    - 1
    held_out:
    - 2000
    - 2001
    - 2002
    - 2003
    - 2004
    - 2005
    - 2006
    - 2007
    - 2008
    - 2009
    - 2010
    - 2011
    - 2012
    - 2013
    - 2014
    - 2015
    - 2016
    - 2017
    - 2018
    - 2019
    max_steps: null
  backend:
    backend: local
    workers: 2
    ray_address: null
  trials:
  - number: 0
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.6088438751830741
      stall_speed: 0.2996578138516609
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5828946737862113
    value: -0.0029865716062728856
  - number: 1
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 2.7712598411120055
      hold_converged: true
    value: 0.758214510253101
  - number: 2
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 7.7462354440797085
      hold_converged: true
    value: 1.0099953736371292
  - number: 3
    state: FAIL
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 0.6526555230997048
      stall_speed: 1.9044552586001469
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 0.8313502338034566
    value: null
  - number: 4
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.6088438751830741
      stall_speed: 0.28209609483742254
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5828946737862113
    value: -0.0030339998876743814
  - number: 5
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 2.7712598411120055
      hold_converged: true
    value: 0.758214510253101
  - number: 6
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 0.6103037429286972
      hold_converged: true
    value: 1.009836677650267
  - number: 7
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 7.771019995817163
      stall_speed: 0.9916056764542466
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 0.8310583435011244
    value: 1.0099944324508578
  - number: 8
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 2.8017623946545673
      hold_converged: true
    value: 1.0099723525811557
  - number: 9
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 2.4759009728792907
      stall_speed: 0.7747450410289615
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 0.9833080845832453
    value: -0.006565039878789318
  - number: 10
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 1.6615359976524282
      hold_converged: true
    value: 1.0099967483096641
  - number: 11
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 0.6188320352864287
      stall_speed: 0.5043646117332142
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.2118511974636352
    value: -0.008207312836708464
  - number: 12
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 7.2312208009079075
      hold_converged: true
    value: 1.0099955230690614
  - number: 13
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 2.355234921022447
      hold_converged: false
    value: 1.0099967848765006
  - number: 14
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: random
      n_pairs: 5000
      n_words: 300
      gain: 2.2222675843527013
      hold_converged: false
    value: 0.7089674410052818
  - number: 15
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 2.3758973875554834
      hold_converged: false
    value: 0.9597980090149307
  - number: 16
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 1.5621046000523215
      stall_speed: 0.4726175407674058
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2521149847211124
    value: 0.30562968326491047
  - number: 17
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 1.2525866563577441
      hold_converged: false
    value: 0.9097772298602431
  - number: 18
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 4.696588392431574
      hold_converged: false
    value: 0.9597936823090853
  - number: 19
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 1.1057655472891623
      hold_converged: true
    value: 1.009966467693241
  - number: 20
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 4.274609698262146
      hold_converged: false
    value: 1.01
  - number: 21
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 3.9718035029027696
      hold_converged: false
    value: 0.9345341810475136
  - number: 22
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 3.780867362072561
      stall_speed: 0.4789348317530786
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.2986685444798236
    value: 0.8046368040367584
  - number: 23
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 5.966691228744395
      hold_converged: false
    value: 1.0099977326418117
  - number: 24
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 7.676653810025249
      hold_converged: false
    value: 1.0099959540554484
  - number: 25
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 2.7921715348776566
      hold_converged: false
    value: 1.0099292914689053
  - number: 26
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 3.6802726155285077
      hold_converged: false
    value: 1.0099981671056562
  - number: 27
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 5.196425120873983
      hold_converged: false
    value: 1.0098786482067694
  - number: 28
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.1064540277633084
      hold_converged: false
    value: 1.00999756971787
  - number: 29
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 5.216068406230217
      hold_converged: false
    value: 1.0099982214136367
  - number: 30
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 3.160694826233535
      hold_converged: false
    value: 1.0099957504828996
  - number: 31
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: random
      n_pairs: 5000
      n_words: 300
      gain: 4.150352764008669
      stall_speed: 0.6711238677750563
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.046397711815553
    value: 0.09840653863956977
  - number: 32
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 5.6021800510565685
      hold_converged: false
    value: 0.9094565465508
  - number: 33
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.77220665512762
      hold_converged: false
    value: 1.01
  - number: 34
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.986034410517601
      hold_converged: false
    value: 1.009986160663561
  - number: 35
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.906641983444618
      stall_speed: 0.35104170331760326
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.4065307427126765
    value: 0.20436786002107102
  - number: 36
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 100
      gain: 5.787720594201563
      hold_converged: false
    value: 1.0099676106950726
  - number: 37
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 6.9101624481010235
      hold_converged: false
    value: 1.0099986083579982
  - number: 38
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 7.384590200922467
      hold_converged: false
    value: 1.0099988220699703
  - number: 39
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 6.827771413693972
      hold_converged: false
    value: 1.009998499742037
  - number: 40
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 4.958235236211662
      hold_converged: true
    value: 1.0099999601666174
  - number: 41
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 4.411789556611783
      hold_converged: true
    value: 1.0099967075786787
  - number: 42
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.504982619077945
      hold_converged: true
    value: 1.0099861379388706
  - number: 43
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.989779879408875
      hold_converged: false
    value: 1.0099991107068185
  - number: 44
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 4.116528722084252
      hold_converged: false
    value: 1.0099666854700748
  - number: 45
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.4085906752750046
      hold_converged: true
    value: 1.01
  - number: 46
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 1.388137684257008
      hold_converged: false
    value: 1.0099927962731508
  - number: 47
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 2.426634301535484
      hold_converged: false
    value: 1.0099946369730712
  - number: 48
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.6881141476390443
      hold_converged: false
    value: 1.0098296852938902
  - number: 49
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.1560504082492202
      hold_converged: false
    value: 1.0099984793765444
  - number: 50
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.8141694990434885
      hold_converged: true
    value: 1.01
  - number: 51
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.327591902720403
      hold_converged: true
    value: 1.0099982245692305
  - number: 52
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 3.4759460216144964
      hold_converged: true
    value: 0.9347576261287769
  - number: 53
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 6.15922023636978
      hold_converged: true
    value: 1.009970330295824
  - number: 54
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.145973785444772
      hold_converged: true
    value: 1.0099979163791915
  - number: 55
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 2.2846424415796274
      hold_converged: true
    value: 1.01
  - number: 56
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 4.021463913735464
      hold_converged: true
    value: 0.7832502420215836
  - number: 57
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.3554560092172157
      hold_converged: true
    value: 0.9092967278300574
  - number: 58
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.618901642570621
      hold_converged: true
    value: 1.01
  - number: 59
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.5687207034973099
      hold_converged: true
    value: 1.0099962504488578
  - number: 60
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.561502105701879
      hold_converged: true
    value: 1.01
  chosen:
    number: 20
    value: 1.01
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 4.274609698262146
      hold_converged: false
    latency_median_ms: 1.77
  held_out:
    seeds: 2000-2019
    success_rate: 0.95
    normalized_performance: 0.984389747263525
  package_version: 0.3.0
