format: cloth_servo_suite.recipe/1
tasks:
  ClothPlace-v0:
    method: how
    goal_mode: sequence
    camera: main+top
    env:
      intermediate_goals:
      - lifted
      - carried
      carried_overshoot: 1.2537408827422696
    dictionary:
      kmeans_dims: 64
      seeds: 0-59
      pairs: random
      n_pairs: 15000
      n_words: 500
      local_stride: 3
    params:
      gain: 4.667082624361565
      stall_speed: 0.2808542461749573
      hold_converged: false
      approach_error: 0.6
      approach_speed: 0.4
      local_demos: 10
provenance:
  task: ClothPlace-v0
  task_env: {}
  search_space:
  - name: goal_mode
    where: recipe
    choices:
    - single
    - sequence
    - set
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
    - main+top
    - wide+top
    low: null
    high: null
    log: false
    when: []
    meaning: 'the camera of the demonstrations and the servo (''+'': the views side
      by side)'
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
  - name: over_height
    where: env
    choices: []
    low: 0.01
    high: 0.04
    log: false
    when:
    - sequence
    meaning: the fold's held edge above the table at its 'over' goal (metres)
  - name: final_approach
    where: params
    choices:
    - 'off'
    - approach
    - approach+pose
    low: null
    high: null
    log: false
    when:
    - sequence
    meaning: 'on the last goal: ''approach'' caps the speed near it (approach_error
      0.6, approach_speed 0.4); ''+pose'' also codes 80 pose words (one camera only:
      dropped with views joined)'
  - name: local_words
    where: params
    choices:
    - false
    - true
    low: null
    high: null
    log: false
    when: []
    meaning: code the last goal over the goal-local words of the 10 demonstrations
      ending nearest it (the dictionary keeps every 3rd frame's)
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
    timeout_min: 35.0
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
      camera: wide+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 100
      gain: 0.5288291432933613
      stall_speed: 0.7929158616660555
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.1691834898023457
      final_approach: 'off'
      local_words: true
    value: 0.053285672144415444
  - number: 1
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.1756828975183806
      hold_converged: false
      local_words: true
    value: 0.30473664586046884
  - number: 2
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 1.389822539017561
      stall_speed: 0.7802381572736997
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.1749209613181613
      final_approach: 'off'
      local_words: true
    value: 0.15401924142074983
  - number: 3
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 3.643459152529807
      stall_speed: 0.3734047502312457
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 0.8037563809540377
      final_approach: approach+pose
      local_words: false
    value: 0.23106196487175787
  - number: 4
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 2.0073574326436385
      stall_speed: 0.940935195422949
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.0412598533396396
      final_approach: 'off'
      local_words: false
    value: 0.17874849971688178
  - number: 5
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 7.025849031854032
      hold_converged: false
      local_words: true
    value: 0.3047110622779585
  - number: 6
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 1.6417498810230537
      hold_converged: false
      local_words: true
    value: 0.25459339388893565
  - number: 7
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 1.8886595843843774
      hold_converged: false
      local_words: true
    value: 0.15323680890519248
  - number: 8
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.6131616149420696
      hold_converged: false
      local_words: true
    value: 0.25531057834471765
  - number: 9
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide+top
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 300
      gain: 5.422546162563353
      hold_converged: false
      local_words: true
    value: 0.3045785344819021
  - number: 10
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 0.8733642454984691
      stall_speed: 0.25617494266627067
      hold_converged: true
      intermediate_goals: carried
      carried_overshoot: 1.5818388191710557
      final_approach: approach
      local_words: false
    value: 0.0
  - number: 11
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 4.562977780520095
      hold_converged: false
      local_words: true
    value: 0.3047452666467049
  - number: 12
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.7463109281006077
      hold_converged: false
      local_words: true
    value: 0.2
  - number: 13
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.458109433725285
      hold_converged: false
      local_words: false
    value: 0.18018545233137975
  - number: 14
    state: COMPLETE
    params:
      goal_mode: single
      camera: main+top
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 3.987308422133391
      hold_converged: true
      local_words: true
    value: 0.3034731612043328
  - number: 15
    state: PRUNED
    params:
      goal_mode: single
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.580912136586854
      hold_converged: false
      local_words: false
    value: 0.2
  - number: 16
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 2.0476050176797105
      stall_speed: 0.48507189323377087
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.5578121699867664
      final_approach: approach+pose
      local_words: true
    value: 0.3
  - number: 17
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.77321299900888
      stall_speed: 0.543767111224237
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.376937006782215
      final_approach: approach
      local_words: true
    value: 0.4571046376517438
  - number: 18
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 2.3917359666679
      stall_speed: 0.5258183219418199
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3668137037263994
      final_approach: approach
      local_words: true
    value: 0.5073805782948679
  - number: 19
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 2.085702464565294
      stall_speed: 0.5370852851673985
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3531857053877945
      final_approach: approach
      local_words: true
    value: 0.4571599865233417
  - number: 20
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 1.6525465631736305
      stall_speed: 0.5369713112025565
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3373754516509753
      final_approach: approach
      local_words: true
    value: 0.40714681224027766
  - number: 21
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 4.497014969359466
      stall_speed: 0.5431743696911192
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3950156283097885
      final_approach: approach
      local_words: true
    value: 0.6073381353332663
  - number: 22
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 6.104700308425386
      stall_speed: 0.4490169595551658
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.3987264904036103
      final_approach: approach
      local_words: true
    value: 0.48142841440274203
  - number: 23
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 5.867850500705783
      stall_speed: 0.4027183734035217
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4497403679375402
      final_approach: approach
      local_words: true
    value: 0.6318377419641421
  - number: 24
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 4.148055282627021
      stall_speed: 0.36313233598614
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4741019542211762
      final_approach: approach
      local_words: true
    value: 0.6080700088373842
  - number: 25
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 3.476412923021762
      stall_speed: 0.3478965179367495
      hold_converged: true
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4842231219978923
      final_approach: approach
      local_words: true
    value: 0.5067890518389008
  - number: 26
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 6.34854023557763
      stall_speed: 0.35595180611059685
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4553867142856414
      final_approach: approach
      local_words: true
    value: 0.6328909728066372
  - number: 27
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 100
      gain: 7.306317095229006
      stall_speed: 0.3311320203017166
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.4914694538276545
      final_approach: approach
      local_words: true
    value: 0.5324730858218008
  - number: 28
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 4.667082624361565
      stall_speed: 0.2808542461749573
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.2537408827422696
      final_approach: approach
      local_words: true
    value: 0.7835057653003941
  - number: 29
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 5.247545164564361
      stall_speed: 0.2675998470147476
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2318884015850022
      final_approach: approach+pose
      local_words: true
    value: 0.7333332222595967
  - number: 30
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 2.328533721017485
      stall_speed: 0.26675597356227737
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2265253586165894
      final_approach: approach+pose
      local_words: false
    value: 0.6828361293494052
  - number: 31
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 2.0904747309367036
      stall_speed: 0.26365036584052315
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2352258103983615
      final_approach: approach+pose
      local_words: false
    value: 0.6578064807047527
  - number: 32
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 1.6585153911866068
      stall_speed: 0.2501367341027029
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2331250816282686
      final_approach: approach+pose
      local_words: false
    value: 0.5
  - number: 33
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main+top
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 2.5808160180447053
      stall_speed: 0.29404750363949417
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2354278060735673
      final_approach: approach+pose
      local_words: false
    value: 0.4
  - number: 34
    state: PRUNED
    params:
      goal_mode: single
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 4.388480289234003
      hold_converged: false
      local_words: false
    value: 0.3
  - number: 35
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main+top
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 3.843757972200856
      stall_speed: 0.29298505606112857
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.0495362299584574
      final_approach: approach+pose
      local_words: true
    value: 0.5823047264872843
  - number: 36
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 0.9578190728168401
      stall_speed: 0.28331082994691587
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.2514253827028934
      final_approach: approach+pose
      local_words: false
    value: 0.4
  - number: 37
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide+top
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 4.414788996995411
      stall_speed: 0.31001298585509
      hold_converged: false
      intermediate_goals: carried
      carried_overshoot: 1.0947121222207299
      final_approach: approach+pose
      local_words: false
    value: 0.4
  chosen:
    number: 28
    value: 0.7835057653003941
    params:
      goal_mode: sequence
      camera: main+top
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 500
      gain: 4.667082624361565
      stall_speed: 0.2808542461749573
      hold_converged: false
      intermediate_goals: lifted+carried
      carried_overshoot: 1.2537408827422696
      final_approach: approach
      local_words: true
    latency_median_ms: 4.72485
  held_out:
    seeds: 2000-2019
    success_rate: 0.95
    normalized_performance: 0.865351909670178
  package_version: 0.3.0
