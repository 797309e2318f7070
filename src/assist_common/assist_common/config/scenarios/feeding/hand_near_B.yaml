# §1.3.6 case 3: right hand close to the goal B, just below AB.
human: {right_hand: {center: [0.0, 0.29, 0.46]}}
