# §1.3.6 case 1: right hand close to the start A.
human: {right_hand: {center: [0.0, 0.56, 0.31]}}
